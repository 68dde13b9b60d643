#!/usr/bin/env bash
# private_slurm.sh: a throw-away single-node Slurm cluster for tests (the bench's
# Slurm backend is tested against it).
#
#   eval "$(tests/slurm/private_slurm.sh start "$tmp/slurm")"   # sets SLURM_CONF
#   sbatch --parsable ...; squeue ...; scancel ...
#   tests/slurm/private_slurm.sh stop "$tmp/slurm"             # exit 0 even if down
#
# start writes everything into DIR, starts munged, slurmctld and slurmd, waits
# (at most 30 s, ~0.5 s here) for the node to be idle and prints one line,
# "export SLURM_CONF=DIR/slurm.conf"; on failure it prints the logs' tails on
# stderr, stops what it started and exits 1. stop ends the jobs, then the daemons
# (SIGTERM, SIGKILL after ~10 s) and waits until they are gone.
#
# Facts that shaped it (Debian 12: slurm-wlm 22.05.8, munge 0.5.15):
#  - Nothing outside DIR is read or written (no /etc/slurm, /etc/munge, /var, /run):
#    munged has its own key and socket, and slurm.conf's AuthInfo hands that socket
#    to the daemons and to every client command (sbatch, squeue, scancel).
#  - No systemd and no usable cgroups: ProctrackType=proctrack/pgid, task/none.
#    Memory and CPU limits are NOT enforced. A job's process group gets the
#    signals; a child that calls setsid escapes them and outlives the job.
#  - Root: slurmctld and slurmd run as root (SlurmUser=root), jobs as the submitter.
#  - Other runs may share the machine: both TCP ports are drawn at random in
#    20000-40000 and checked free, and stop kills only pids from DIR's pid files
#    (checked to still name DIR) and the step daemons holding DIR's files open,
#    never by name.
#  - No slurmdbd, so no sacct: a finished job stays in scontrol/squeue -t all for
#    MinJobAge=300 s (purged 300-360 s after its end); DIR/jobcomp.txt keeps one
#    line per finished job (JobState=, ExitCode=) for good.
#  - scancel sends SIGCONT+SIGTERM, then SIGKILL after KillWait=10 s.
#  - State is wiped at each start: job ids begin at 1 again.
#  - PRIVATE_SLURM_PROCTRACK=proctrack/linuxproc picks the other tracker.
set -euo pipefail

usage() { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
cmd=$1
D=$2
case "$D" in /*) ;; *) D="$PWD/$D" ;; esac
D=${D%/}
# The daemons are started with the physical path; stop must match it.
[ -d "$D" ] && D=$(cd "$D" && pwd -P)

# pid of a daemon, from its pid file, only if it is alive and really ours: a pid file
# left by a crashed run may name a pid that now belongs to someone else.
our_pid() {
  local f=$1 pid
  [ -s "$f" ] || return 1
  pid=$(tr -dc 0-9 <"$f")
  [ -n "$pid" ] && [ -r "/proc/$pid/cmdline" ] || return 1
  # A zombie (exited, parent not reaped yet) is gone for our purposes.
  [ "$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null)" != Z ] || return 1
  tr '\0' ' ' <"/proc/$pid/cmdline" | grep -qF -- "$D/" || return 1
  echo "$pid"
}

alive() {
  [ -r "/proc/$1/stat" ] && [ "$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null)" != Z ]
}

# slurmstepd (one per job step) keeps running when slurmd stops, and its command
# line does not name DIR; it is ours if it holds DIR/slurmd.log open.
our_stepds() {
  local p comm f
  for p in /proc/[0-9]*; do
    comm=
    { read -r comm <"$p/comm"; } 2>/dev/null || continue
    [ "$comm" = slurmstepd ] || continue
    for f in "$p"/fd/*; do
      case "$(readlink "$f" 2>/dev/null)" in "$D"/*) echo "${p#/proc/}"; break ;; esac
    done
  done
}

descendants() {
  local kid
  # shellcheck disable=SC2013 # one pid per word
  for kid in $(cat /proc/"$1"/task/*/children 2>/dev/null); do
    echo "$kid"
    descendants "$kid"
  done
}

# TERM, then KILL after ~10 s: slurmctld saves its state on TERM and is quick.
stop_pids() {
  local pids=("$@") p
  [ ${#pids[@]} -gt 0 ] || return 0
  kill -TERM "${pids[@]}" 2>/dev/null || true
  for _ in $(seq 100); do
    local left=()
    for p in "${pids[@]}"; do alive "$p" && left+=("$p"); done
    [ ${#left[@]} -gt 0 ] || return 0
    sleep 0.1
  done
  kill -KILL "${left[@]}" 2>/dev/null || true
  for _ in $(seq 50); do
    local left2=()
    for p in "${left[@]}"; do alive "$p" && left2+=("$p"); done
    [ ${#left2[@]} -gt 0 ] || return 0
    sleep 0.1
  done
}

# The job processes under our step daemons, by process group too: under
# proctrack/pgid a "cmd &" whose parent exited is no longer a descendant.
job_pids() {
  local s k
  for s in "$@"; do
    for k in $(descendants "$s"); do
      echo "$k"
      # shellcheck disable=SC2009 # ps is the portable way to list a process group
      ps -eo pid=,pgid= | awk -v g="$k" '$2 == g {print $1}'
    done
  done | sort -u
}

do_stop() {
  local p pids stepds jobs
  # Jobs first: slurmd does not end them when it stops, and slurmstepd's command
  # line does not name DIR. scancel so that no pending job starts meanwhile; then
  # SIGKILL at once rather than scancel's KillWait grace.
  if [ -f "$D/slurm.conf" ] && our_pid "$D/slurmctld.pid" >/dev/null; then
    jobs=$(SLURM_CONF="$D/slurm.conf" timeout 5 squeue -h -o %F 2>/dev/null | sort -u) || true
    # shellcheck disable=SC2086
    [ -z "$jobs" ] || SLURM_CONF="$D/slurm.conf" timeout 5 scancel $jobs 2>/dev/null || true
  fi
  stepds=$(our_stepds)
  if [ -n "$stepds" ]; then
    # shellcheck disable=SC2086
    pids=$(job_pids $stepds)
    # shellcheck disable=SC2086
    [ -z "$pids" ] || kill -KILL $pids 2>/dev/null || true
  fi
  # Let the step daemons see their jobs gone and report to slurmd (~1-3 s).
  for _ in $(seq 20); do
    [ -n "$(our_stepds)" ] || break
    sleep 0.25
  done
  # slurmd before slurmctld: a slurmd that still owes slurmctld an "epilog
  # complete" retries for 10 s before it exits.
  for p in "$D/slurmd.pid" "$D/slurmctld.pid"; do
    pids=()
    p=$(our_pid "$p") && pids+=("$p")
    stop_pids "${pids[@]}"
  done
  # Whatever is left (a step daemon that hung, a job started meanwhile).
  stepds=$(our_stepds)
  if [ -n "$stepds" ]; then
    # shellcheck disable=SC2086,SC2046
    kill -KILL $stepds $(job_pids $stepds) 2>/dev/null || true
  fi
  # munged last: slurmctld and slurmd need it to the end.
  pids=()
  p=$(our_pid "$D/munge-run/munged.pid") && pids+=("$p")
  stop_pids "${pids[@]}"
  rm -f "$D/munge-run/munge.socket" "$D/munge-run/munge.socket.lock"
  return 0
}

port_free() {
  local hex
  hex=$(printf ':%04X ' "$1")
  # Any socket on that local port, listening or not (also IPv6).
  if cat /proc/net/tcp /proc/net/tcp6 2>/dev/null | awk '{print $2}' | grep -q -- "${hex% }\$"; then
    return 1
  fi
  # And nobody answers there (in case /proc/net lies, as in some sandboxes).
  ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null
}

pick_port() {
  local p
  for _ in $(seq 200); do
    p=$((20000 + RANDOM % 20001))
    [ "$p" != "${1:-}" ] && port_free "$p" && { echo "$p"; return 0; }
  done
  return 1
}

fail() {
  echo "private_slurm.sh: $*" >&2
  local f
  for f in daemons.out slurmctld.log slurmd.log munged.log; do
    if [ -s "$D/$f" ]; then echo "--- tail $D/$f" >&2; tail -n 20 "$D/$f" >&2; fi
  done
  do_stop >/dev/null 2>&1 || true
  exit 1
}

do_start() {
  local H cpus mem ctld_port d_port t0 state p c
  for c in munged slurmctld slurmd sinfo; do
    command -v "$c" >/dev/null || { echo "private_slurm.sh: $c not found (apt-get install slurm-wlm munge)" >&2; exit 1; }
  done
  if our_pid "$D/slurmctld.pid" >/dev/null || our_pid "$D/munge-run/munged.pid" >/dev/null; then
    echo "private_slurm.sh: a cluster is already running in $D (stop it first)" >&2
    exit 1
  fi
  mkdir -p "$D"
  D=$(cd "$D" && pwd -P)
  t0=$(date +%s%N)
  rm -rf "$D/state" "$D/spool" "$D/munge-run"
  rm -f "$D"/{munged,slurmctld,slurmd}.log "$D"/{slurmctld,slurmd}.pid "$D/daemons.out" "$D/jobcomp.txt"
  mkdir -p "$D/state" "$D/spool" "$D/munge-run"
  # munged refuses a socket directory that others can write to.
  chmod 755 "$D/munge-run"

  # Its own key and socket: the system munged (if any) is not needed and not disturbed.
  dd if=/dev/urandom bs=1 count=1024 of="$D/munge.key" 2>/dev/null
  chmod 400 "$D/munge.key"
  # Daemons get stdout/stderr away from ours: a caller's $(...) would otherwise wait
  # for them to exit.
  munged --key-file="$D/munge.key" --socket="$D/munge-run/munge.socket" \
    --pid-file="$D/munge-run/munged.pid" --log-file="$D/munged.log" \
    --seed-file="$D/munge.seed" </dev/null >>"$D/daemons.out" 2>&1 \
    || fail "munged did not start"
  for _ in $(seq 50); do [ -S "$D/munge-run/munge.socket" ] && break; sleep 0.1; done
  [ -S "$D/munge-run/munge.socket" ] || fail "munged made no socket"

  H=$(hostname -s)
  cpus=$(nproc)
  # slurmd drains a node that claims more memory than it finds; stay below what is free.
  mem=$(free -m | awk '/^Mem:/ {print int($7 * 0.9)}')
  ctld_port=$(pick_port) || fail "no free port"
  d_port=$(pick_port "$ctld_port") || fail "no free port"

  cat >"$D/slurm.conf" <<EOF
# Written by tests/slurm/private_slurm.sh; all paths inside $D.
ClusterName=local
# Addresses given, so nothing depends on what the host name resolves to.
SlurmctldHost=$H(127.0.0.1)
# Clients (sbatch, squeue, scancel) read AuthInfo here too, so they reach our munged.
AuthType=auth/munge
AuthInfo=socket=$D/munge-run/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
# No cgroups here. proctrack/pgid signals and, when the batch script ends, kills
# its whole process group, also children whose parent already exited; only a
# child that calls setsid escapes. proctrack/linuxproc (by parent pid) reaches
# setsid children but loses every orphan: a "cmd &" left behind by a batch script
# runs on after the job ends, and scancel does not reach it either. pgid's price:
# a job whose processes were killed stays COMPLETING 1-3 s longer.
ProctrackType=${PRIVATE_SLURM_PROCTRACK:-proctrack/pgid}
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
# No slurmdbd: a finished job stays in squeue/scontrol for MinJobAge seconds, and
# jobcomp/filetxt keeps a line per finished job for good.
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$D/jobcomp.txt
MinJobAge=300
# scancel: SIGTERM, then SIGKILL after KillWait seconds.
KillWait=10
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
# Without it a job that gives no --mem is allocated the whole node's memory, and
# jobs run one at a time however many CPUs are free.
DefMemPerCPU=$((mem / cpus))
MpiDefault=none
# The default (/bin/mail) is not installed; slurmctld would log an error at start.
MailProg=/bin/true
# A node that was DOWN (say slurmd restarted) comes back by itself once it registers.
ReturnToService=2
# Tests want results fast: by default a batch job waits up to 3 s for the next
# scheduling pass (measured 1-3 s from sbatch to start); with these, ~0.3 s.
SchedulerParameters=sched_interval=2,batch_sched_delay=0
NodeName=$H NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$H Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$D/slurm.conf"

  slurmctld -f "$SLURM_CONF" </dev/null >>"$D/daemons.out" 2>&1 || fail "slurmctld did not start"
  slurmd -f "$SLURM_CONF" </dev/null >>"$D/daemons.out" 2>&1 || fail "slurmd did not start"

  state=
  SECONDS=0
  while [ "$SECONDS" -lt 30 ]; do
    state=$(timeout 5 sinfo -h -n "$H" -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    # The daemons write their pid files a moment after they fork.
    for p in slurmctld slurmd; do
      if [ -s "$D/$p.pid" ] || [ "$SECONDS" -ge 5 ]; then
        our_pid "$D/$p.pid" >/dev/null || fail "$p died (or wrote no pid file)"
      fi
    done
    sleep 0.2
  done
  [ "$state" = idle ] || fail "node $H not idle after 30 s (sinfo says '${state}')"
  echo "started in $(( ($(date +%s%N) - t0) / 1000000 )) ms (ports $ctld_port/$d_port)" >>"$D/daemons.out"
  echo "export SLURM_CONF=$D/slurm.conf"
}

case "$cmd" in
  start) do_start ;;
  stop) do_stop ;;
  *) usage ;;
esac
