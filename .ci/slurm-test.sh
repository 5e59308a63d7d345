#!/usr/bin/env bash
# `cargo xtask slurm` on a real Slurm: a one-node cluster on this host (munged, slurmctld, slurmd under a private
# configuration in a scratch folder), a tiny grid submitted as the job array the xtask writes, then one array task
# cancelled mid-run, resubmitted as its own interrupt message says, and checked to resume from its checkpoint.
#
# Run by .ci/run as root on Debian 12; also how a user tests a cluster setup (docs/REPRODUCTION.md, "On a Slurm
# cluster"). No systemd and no cgroups are needed (proctrack/linuxproc, task/none). The daemons are stopped and the
# scratch folder removed on every exit; any failed check exits non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)

say() { echo "slurm-test: $*"; }
fail() {
  echo "slurm-test: FAILED: $*" >&2
  exit 1
}

# 1. Debian's Slurm and MUNGE.
if ! command -v slurmctld >/dev/null 2>&1 || ! command -v slurmd >/dev/null 2>&1 ||
  ! command -v munged >/dev/null 2>&1 || ! command -v sbatch >/dev/null 2>&1; then
  say "installing slurm-wlm and munge"
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends slurm-wlm munge
fi

work=$(mktemp -d /tmp/slurm-test.XXXXXX)
chmod 755 "$work"
export SLURM_CONF="$work/slurm.conf"
daemon_pids=()
cleanup() {
  local status=$?
  if [ "$status" -ne 0 ]; then
    for log in "$work"/*.log "$work"/jobs/slurm-*.out; do
      [ -f "$log" ] || continue
      echo "----- $log (last 40 lines)" >&2
      tail -n 40 "$log" >&2 || true
    done
  fi
  scancel --quiet --user=root >/dev/null 2>&1 || true
  # Only the daemons this script started, by the ids they wrote.
  for pid_file in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munged.pid"; do
    if [ -s "$pid_file" ]; then
      pid=$(cat "$pid_file")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
  done
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT

# 2. MUNGE with a key of its own, on a socket of its own (nothing of a system installation is touched).
mkdir -p "$work/munge"
chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/munge.sock" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge/munge.seed"
munge --socket="$work/munge/munge.sock" -n | unmunge --socket="$work/munge/munge.sock" >/dev/null ||
  fail "munge cannot encode and decode a credential"

# 3. One node: this machine's cores and memory, as slurmd itself reports them.
node=$(hostname -s)
hardware=$(slurmd -C | head -n 1)
cpus=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<<"$hardware")
memory=$(sed -n 's/.* RealMemory=\([0-9]*\).*/\1/p' <<<"$hardware")
[ -n "$cpus" ] && [ -n "$memory" ] || fail "cannot read the hardware from \`slurmd -C\`: $hardware"
[ "$cpus" -ge 2 ] || fail "the test needs 2 CPUs (two array tasks at once); slurmd reports $cpus"
mkdir -p "$work/state" "$work/spool" "$work/jobs"
cat >"$SLURM_CONF" <<EOF
ClusterName=ci
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
KillWait=10
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "node $node is not idle after 20 s (state: ${state:-none})"
say "one-node cluster up: $node, $cpus CPUs, $memory MB"

# 4. A tiny grid: Pendulum, two algorithms, two seeds, a few dozen episodes; two shards of 3 runs each.
cargo build --quiet --release -p xtask
results="$work/results"
grid=(--tasks pendulum --algos ppo-clip,ppo-kl --seeds 0,1 --episodes 40 --eval-episodes 2 --results "$results")
cargo xtask slurm --shards 2 --cpus-per-task 1 --time 00:10:00 --mem 500M --out "$work/grid.slurm" \
  -- "${grid[@]}" >"$work/slurm-grid.txt"
cat "$work/slurm-grid.txt"
report_command=$(grep -A1 'build the report' "$work/slurm-grid.txt" | tail -n 1)
[[ "$report_command" == *"--results $results/paper "* ]] || fail "the report hint ignores --results: $report_command"
(cd "$work/jobs" && sbatch --wait "$work/grid.slurm") || fail "the grid's job array failed"
for seed in 0 1; do
  for algo in ppo-clip ppo-kl; do
    [ -f "$results/paper/pendulum/$algo/seed-$seed/eval.json" ] || fail "pendulum/$algo/seed-$seed did not finish"
  done
done
for baseline in random zero; do
  [ -f "$results/paper/pendulum/$baseline/seed-0/eval.json" ] || fail "baseline $baseline did not finish"
done
(cd "$repo" && eval "$report_command") || fail "the printed report command failed"
[ -f "$results/paper/report/report.md" ] && [ -f "$results/paper/report/table3.md" ] ||
  fail "the merged report was not built"
say "grid of 6 runs finished on 2 array tasks; merged report built"

# 5. Cancel one array task mid-run, resubmit it as its interrupt message says, and check that it resumes.
long="$work/long"
episodes=1500
cargo xtask slurm --shards 2 --cpus-per-task 1 --time 00:10:00 --mem 500M --out "$work/long.slurm" \
  -- --tasks pendulum --algos ppo-kl --seeds 0,1 --episodes "$episodes" --eval-episodes 2 --no-baselines \
  --set run.checkpoint_every=20 --progress-every 0.2 --results "$long" >/dev/null
job=$(cd "$work/jobs" && sbatch --parsable "$work/long.slurm")
job=${job%%;*}
out="$work/jobs/slurm-${job}_1.out"
# Block on the task's own output until it has trained 100+ episodes (so at least one checkpoint exists).
line=$(timeout 120 tail -n +1 -F "$out" 2>/dev/null | grep -m 1 -E 'this process: [0-9]{3,} episodes' || true)
[ -n "$line" ] || fail "array task ${job}_1 wrote no progress line with 100+ episodes within 120 s"
run_dir="$long/paper/pendulum/ppo-kl/seed-0"
[ -f "$run_dir/checkpoint.bin" ] || fail "no checkpoint in $run_dir at: $line"
[ ! -f "$run_dir/eval.json" ] || fail "$run_dir finished before it could be cancelled"
scancel "${job}_1"
# Wait for the cancelled task to be gone: a job that depends on it ends only after it.
sbatch --quiet --wait --dependency="afterany:${job}_1" --output=/dev/null --wrap true
grep -q 'interrupted by SIGTERM' "$out" || fail "the cancelled task did not report its interrupt"
resubmit=$(sed -n 's/^or: //p' "$out" | head -n 1)
[ "$resubmit" = "sbatch --array=1 $work/long.slurm" ] || fail "unexpected resubmit hint: '$resubmit'"
[ ! -f "$run_dir/eval.json" ] || fail "the cancelled run has an eval.json"
say "cancelled ${job}_1 at: $line"
again=$(cd "$work/jobs" && ${resubmit/sbatch/sbatch --parsable --wait}) || fail "the resubmitted task failed"
again=${again%%;*}
sbatch --quiet --wait --dependency="afterany:${job}" --output=/dev/null --wrap true
resumed_out="$work/jobs/slurm-${again}_1.out"
grep -q '1 runs, 0 finished, 1 to run' "$resumed_out" || fail "the resubmitted task did not find its run unfinished"
[ -f "$run_dir/eval.json" ] || fail "the resumed run did not finish"
[ -f "$long/paper/pendulum/ppo-kl/seed-1/eval.json" ] || fail "the other array task did not finish"
trained=$(grep -E '^progress: ' "$resumed_out" | tail -n 1 | sed -n 's/.*this process: \([0-9]*\) episodes.*/\1/p')
[ -n "$trained" ] && [ "$trained" -lt "$episodes" ] && [ "$trained" -gt 0 ] ||
  fail "the resubmitted task trained ${trained:-?} of $episodes episodes: not a resume from the checkpoint"
rows=$(($(wc -l <"$run_dir/metrics.csv") - 1))
[ "$rows" -eq "$episodes" ] || fail "metrics.csv has $rows rows, expected one per episode ($episodes)"
say "resubmitted task resumed from the checkpoint: trained $trained of $episodes episodes; $rows metrics rows"
say "passed"
