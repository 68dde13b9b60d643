#!/usr/bin/env python3
"""The accuracy check of docs/numerics.md, Mesh refinement: every result of every method (heuristic,
baselines nearest and min-turn, bnb and Bonmin at 20 s up to 10 waypoints) on generated
lattice, lines, random and ring families of 5 to 100 waypoints (seed 1, default and halved
t_final) and on the paper's instances, against a cold uniform S = 12 solve of the same
order and the per-phase replay of `verify` at 1 mm. One JSON line per result in
OUT_DIR/rows.jsonl. About 50 minutes on 2 cores (--quick: 5 and 10 waypoints only).

Usage: python3 tests/benchmarks/accuracy_check.py BUILD_DIR OUT_DIR [--quick]"""
import json, os, subprocess, sys, time
M = os.path.abspath(sys.argv[1]) + '/multigoal'
out = os.path.abspath(sys.argv[2]); os.makedirs(out, exist_ok=True)
quick = '--quick' in sys.argv
INST = os.path.dirname(os.path.abspath(sys.argv[1])) + '/instances'

def run(args, timeout=3600):
    t = time.time()
    p = subprocess.run([M] + args, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr, time.time() - t

families = []  # (family, name, generate args)
sizes = [5, 10, 20, 40, 100] if not quick else [5, 10]
for n in sizes:
    r = {5: (1, 5), 10: (2, 5), 20: (4, 5), 40: (5, 8), 100: (10, 10)}[n]
    l = {5: ['1', '5'], 10: ['2', '5'], 20: ['4', '5'], 40: ['4', '10'], 100: ['5', '20', '--spacing', '0.06', '--spread', '0.4']}[n]
    families.append(('lattice', f'lattice-{n}', ['lattice', '--rows', str(r[0]), '--cols', str(r[1])]))
    families.append(('lines', f'lines-{n}', ['lines', '--lines', l[0], '--points-per-line', l[1]] + l[2:]))
    families.append(('random', f'random-{n}', ['random', '--points', str(n)]))
    families.append(('ring', f'ring-{n}', ['ring', '--points', str(n)] + {40: ['--radius', '0.45'], 100: ['--radius', '0.55', '--min-spacing', '0.03']}.get(n, [])))

instances = []
for fam, name, g in families:
    path = f'{out}/{name}.json'
    run(['generate'] + g + ['--seed', '1', '--out', path])
    tf = json.load(open(path))['t_final']
    instances.append((fam, path))
    half = f'{out}/{name}-half.json'
    run(['generate'] + g + ['--seed', '1', '--t-final', str(tf / 2), '--name', f'{name}-half', '--out', half])
    instances.append((fam + '-half', half))
if not quick:
    for p in ['LIN-12A', 'LIN-12B', 'LIN-18A', 'LIN-18B', 'LIN-18C', 'LAT-12', 'LAT-18']:
        instances.append(('paper', f'{INST}/{p}.json'))

rows = []
log = open(f'{out}/rows.jsonl', 'a')
for fam, path in instances:
    inst = json.load(open(path)); n = len(inst['waypoints']); stem = os.path.basename(path)[:-5]
    methods = [('heuristic', ['heuristic', path, '--jobs', '2', '--quiet']),
               ('nearest', ['baseline', path, '--method', 'nearest', '--quiet']),
               ('min-turn', ['baseline', path, '--method', 'min-turn', '--quiet'])]
    if n <= 10:
        methods += [('bnb', ['bnb', path, '--time-limit', '20', '--jobs', '2', '--quiet']),
                    ('bonmin', ['bonmin', path, '--time-limit', '20', '--quiet'])]
    for meth, args in methods:
        res = f'{out}/{stem}.{meth}.json'
        code, so, se, wall = run(args + ['--out', res])
        row = {'family': fam, 'instance': stem, 'n': n, 'method': meth, 'code': code, 'wall_s': wall}
        if not os.path.exists(res):
            row['error'] = se[-300:]; rows.append(row); log.write(json.dumps(row) + '\n'); log.flush(); continue
        r = json.load(open(res)); row['status'] = r['status']; row['energy'] = r['energy']
        row['mesh'] = r.get('solver', {}).get('mesh', {}).get('segments_range')
        if r['energy'] is None:
            rows.append(row); log.write(json.dumps(row) + '\n'); log.flush(); continue
        order = ','.join(map(str, r['order']))
        ref = f'{out}/{stem}.{meth}.S12.json'
        run(['solve', path, '--order', order, '--segments', '12', '--uniform-mesh', '--quiet', '--out', ref])
        e12 = json.load(open(ref))['energy'] if os.path.exists(ref) else None
        row['energy_S12'] = e12
        row['rel_diff'] = abs(r['energy'] - e12) / e12 if e12 else None
        code, so, se, _ = run(['verify', res, '--json', '--waypoint-tol', '1e-3', '--goal-tol', '1e-3'])
        v = json.loads(so); row['verify'] = v['passed']
        row['per_phase_miss'] = max(v['max_waypoint_miss'], v['goal_miss'])
        row['open_loop_miss'] = max(v.get('open_loop_max_waypoint_miss', 0), v.get('open_loop_goal_miss', 0))
        rows.append(row); log.write(json.dumps(row) + '\n'); log.flush()
        print(json.dumps(row), flush=True)
