#!/usr/bin/env bash
# A real Slurm cluster in the tests: starts a one-node cluster on localhost (munged, slurmctld,
# slurmd; proctrack/linuxproc, task/none, no cgroups; the node line from `slurmd -C`), submits a
# four-task sweep of short training runs as an array job, requeues one task while it runs
# (`scontrol requeue`), waits, checks every task's network against the same sweep run here
# without interruption (bit for bit), gathers the table, then stops the daemons it started (by
# their pids) and removes its state. Needs root (the daemons run as root); installs Debian's
# slurm-wlm and munge if they are missing.
# Usage: scripts/slurm-local.sh        (KEEP=1 keeps the state folder for a look afterwards)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BIN=$ROOT/target/release/trainer-cli
[ -x "$BIN" ] || cargo build --release --workspace --all-targets --locked
[ "$(id -u)" = 0 ] || { echo "slurm-local: needs root (the daemons run as root)" >&2; exit 2; }
if ! command -v slurmctld > /dev/null || ! command -v slurmd > /dev/null || ! command -v munged > /dev/null; then
  echo "slurm-local: installing slurm-wlm and munge"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge > /dev/null 2>&1 \
    || { apt-get update -q > /dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge > /dev/null; }
fi
started=$SECONDS
STATE=$(mktemp -d /tmp/skyharvest-slurm.XXXXXX)
chmod 700 "$STATE"
export SLURM_CONF=$STATE/slurm.conf
stop_daemons() {
  for name in slurmd slurmctld munged; do
    pid=$(cat "$STATE/$name.pid" 2> /dev/null || true)
    if [ -n "$pid" ] && kill -0 "$pid" 2> /dev/null; then
      kill "$pid" 2> /dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2> /dev/null || true
    fi
  done
  if [ "${KEEP:-0}" = 1 ]; then echo "slurm-local: state kept in $STATE"; else rm -rf "$STATE"; fi
}
fail() {
  echo "slurm-local: FAILED: $*" >&2
  for log in slurmctld.log slurmd.log munged.log; do
    [ -f "$STATE/$log" ] && { echo "== $log (last lines)" >&2; tail -n 15 "$STATE/$log" >&2; }
  done
  exit 1
}
trap stop_daemons EXIT

# munge: its own key, socket and pid file in the state folder.
dd if=/dev/urandom of="$STATE/munge.key" bs=1024 count=1 status=none
chmod 400 "$STATE/munge.key"
munged --force --key-file="$STATE/munge.key" --socket="$STATE/munge.socket" \
  --pid-file="$STATE/munged.pid" --log-file="$STATE/munged.log" --seed-file="$STATE/munge.seed"
for _ in $(seq 50); do [ -S "$STATE/munge.socket" ] && break; sleep 0.1; done
[ -S "$STATE/munge.socket" ] || fail "munged did not start"

# Two free ports for the daemons.
read -r ctld_port d_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
host=$(hostname -s)
node=$(slurmd -C | head -n 1)
mkdir -p "$STATE/ctld" "$STATE/d"
cat > "$SLURM_CONF" << EOF
ClusterName=skyharvest-local
SlurmctldHost=$host
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
AuthType=auth/munge
# cred_expire is also how long a requeued job waits before it may start again (120 s by default).
AuthInfo=socket=$STATE/munge.socket,cred_expire=10
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=2
ReturnToService=2
KillWait=30
MinJobAge=600
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
$node
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$SLURM_CONF" -i || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 150); do
  state=$(sinfo -h -o %T 2> /dev/null | head -n 1 || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "the node is not idle (sinfo says '${state:-nothing}')"
echo "slurm-local: a one-node cluster is up ($(sinfo -h -o '%N %c CPUs %m MB') ) after $((SECONDS - started)) s"

# A four-task sweep of short runs, one CPU a task: two run at once on this two-core machine.
# tests/data/sweep-tiny.toml: the sweep trainer-cli/tests/sweep.rs runs on this machine.
cp tests/data/sweep-tiny.toml "$STATE/sweep.toml"
"$BIN" sweep plan "$STATE/sweep.toml" --out "$STATE/cluster" > /dev/null
t_submit=$SECONDS
job=$(sbatch --parsable "$STATE/cluster/sweep.sbatch") || fail "sbatch refused the array script"
job=${job%%;*}
echo "slurm-local: submitted array job $job (4 tasks)"
# Requeue task 1 once its run has a checkpoint (it is running and has trained some episodes).
for _ in $(seq 600); do
  [ -f "$STATE/cluster/runs/d3qn-seed4/checkpoint/actor.json" ] && break
  sleep 0.1
done
[ -f "$STATE/cluster/runs/d3qn-seed4/checkpoint/actor.json" ] || fail "task 1 never checkpointed"
first_start=$((SECONDS - t_submit))
scontrol requeue "${job}_1" || fail "scontrol requeue ${job}_1 refused"
echo "slurm-local: requeued task 1 after $first_start s"
for _ in $(seq 1500); do
  left=$(squeue -h -j "$job" 2> /dev/null | wc -l)
  [ "$left" = 0 ] && break
  sleep 0.2
done
[ "$left" = 0 ] || fail "the array job did not finish: $(squeue -h -j "$job")"
t_cluster=$((SECONDS - t_submit))
for name in d3qn-seed3 d3qn-seed4 dqn-seed3 dqn-seed4; do
  [ -f "$STATE/cluster/done/$name.json" ] || fail "task $name did not finish: $(cat "$STATE/cluster/status/$name" 2> /dev/null); $(tail -n 5 "$STATE"/cluster/logs/task-*.log)"
done
grep -q "restart 1" "$STATE/cluster/logs/task-1.log" || fail "task 1 was not restarted: $(cat "$STATE/cluster/logs/task-1.log")"
grep -q "resuming after episode" "$STATE/cluster/logs/task-1.log" || fail "task 1 did not resume from its checkpoint: $(cat "$STATE/cluster/logs/task-1.log")"
echo "slurm-local: every task done in $t_cluster s (task 1 requeued, restarted and resumed)"

# The same sweep here, uninterrupted: every network the same, bit for bit.
"$BIN" sweep plan "$STATE/sweep.toml" --out "$STATE/here" > /dev/null
t_here=$SECONDS
"$BIN" sweep run "$STATE/here" --local --parallel 2 > /dev/null
echo "slurm-local: the same sweep here (--local --parallel 2) in $((SECONDS - t_here)) s"
python3 - "$STATE" << 'EOF' || fail "the cluster's networks differ from the local run's"
import json, sys
state = sys.argv[1]
def numbers(path):
    p = json.load(open(path))
    p.pop("meta"); p.pop("name")
    return p
for name in ["d3qn-seed3", "d3qn-seed4", "dqn-seed3", "dqn-seed4"]:
    a, b = (numbers(f"{state}/{where}/done/{name}.json") for where in ("cluster", "here"))
    if a != b:
        sys.exit(f"{name}: the network differs")
print("slurm-local: the four networks equal the local run's, bit for bit (task 1 requeued)")
EOF
"$BIN" sweep gather "$STATE/cluster" > /dev/null || fail "gather refused"
grep -q "| d3qn − dqn | 2 |" "$STATE/cluster/results.md" || fail "the table lacks its comparison: $(cat "$STATE/cluster/results.md")"
echo "slurm-local: gathered $STATE/cluster/results.md; passed in $((SECONDS - started)) s"
