#!/usr/bin/env python3
"""How often the first (uniform S = 3) mesh mis-ranks the multi-start's candidates against
their refined energies, on generated instances with halved t_final (docs/numerics.md, Mesh
refinement). Prints a Markdown table. Run from the repository root after a build:
python3 tests/benchmarks/screening_rank.py [BUILD_DIR]"""
import sys
import json, subprocess, itertools, os
M=os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else 'build') + '/multigoal'
import tempfile
os.chdir(tempfile.mkdtemp(prefix='screening-'))  # instances and results are scratch
gens={'lattice':['lattice','--rows','2','--cols','5'],'lines':['lines','--lines','2','--points-per-line','5'],
      'random':['random','--points','10'],'ring':['ring','--points','10'],
      'lattice20':['lattice','--rows','4','--cols','5'],'random20':['random','--points','20'],'ring20':['ring','--points','20'],'lines20':['lines','--lines','4','--points-per-line','5']}
print('| instance | candidates solved | refined | pairs mis-ranked by S = 3 | S = 3 best is the refined best | cost of taking the S = 3 best |')
print('|---|---|---|---|---|---|')
for name,g in gens.items():
  for seed in [1,2]:
    subprocess.run([M,'generate']+g+['--seed',str(seed),'--out','f.json'],capture_output=True)
    tf=json.load(open('f.json'))['t_final']/2
    inst=f'{name}-s{seed}-half.json'
    subprocess.run([M,'generate']+g+['--seed',str(seed),'--t-final',str(tf),'--out',inst],capture_output=True)
    subprocess.run([M,'heuristic',inst,'--paper-only','--jobs','2','--quiet','--out','h.json'],capture_output=True)
    c=[x for x in json.load(open('h.json'))['candidates'] if x.get('energy') is not None and x.get('first_pass_energy') is not None]
    pairs=[(a,b) for a,b in itertools.combinations(c,2)]
    mis=sum(1 for a,b in pairs if (a['energy']-b['energy'])*(a['first_pass_energy']-b['first_pass_energy'])<0)
    refined=sum(1 for x in c if x.get('mesh_passes',1)>1)
    b1=min(c,key=lambda x:x['first_pass_energy']); bR=min(c,key=lambda x:x['energy'])
    cost=b1['energy']/bR['energy']-1
    print(f"| {inst[:-5]} | {len(c)} | {refined} | {mis} of {len(pairs)} ({100*mis/max(1,len(pairs)):.1f}%) | {'yes' if b1 is bR else 'no'} | {100*cost:.2f}% |",flush=True)
