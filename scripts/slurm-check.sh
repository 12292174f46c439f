#!/usr/bin/env bash
# The SLURM recipes of docs/regression.md and docs/robust.md, run for real on a one-node
# SLURM started here: the nightly array of scripts/slurm/nightly.sbatch with one task
# preempted by SIGTERM and rerun with `sbatch --array=K`, then merged; a robust array of
# scripts/slurm/robust.sbatch with one task preempted and recovered by `scontrol requeue`,
# merged and compared byte for byte with the report of one machine.
#
#   scripts/slurm-check.sh [COATI]     # COATI defaults to the release build of the clone
#
# Needs root and SLURM's daemons (Debian: slurm-wlm and munge; installed with apt-get when
# missing and possible). Exit 0 when every check holds, 1 when one fails, 3 when SLURM
# cannot be had here (nothing was checked). Leaves its files in a temporary directory it
# names; stops the daemons it started.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
coati=${1:-${CARGO_TARGET_DIR:-$repo/target}/release/coati}
coati=$(realpath "$coati")

skip() { echo "slurm check skipped: $*" >&2; exit 3; }
fail() { echo "slurm check FAILED: $*" >&2; exit 1; }
[ -x "$coati" ] || fail "no coati binary at $coati (build it with cargo build --release)"
[ "$(id -u)" -eq 0 ] || skip "the daemons need root"
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    command -v apt-get >/dev/null || skip "slurm-wlm and munge are not installed and there is no apt-get"
    { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends slurm-wlm munge; } \
        >/dev/null 2>&1 || skip "slurm-wlm and munge could not be installed"
fi

! pgrep -x slurmctld >/dev/null || skip "a SLURM controller already runs here; the check starts its own"
! pgrep -f 'slurmstepd: \[' >/dev/null || skip "job steps of another SLURM still run here"

work=$(mktemp -d "${TMPDIR:-/tmp}/coati-slurm-XXXXXX")
host=$(hostname -s)
cpus=$(nproc)
mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
mkdir -p "$work/state" "$work/spool" "$work/results"
export SLURM_CONF=$work/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=coati-check
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=3600
KillWait=30
NodeName=$host CPUs=$cpus RealMemory=${mem:-1024} State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

started_munge=
if ! pgrep -x munged >/dev/null; then
    mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null || true
    munged --force >/dev/null 2>&1 || su -s /bin/sh munge -c munged >/dev/null 2>&1 || skip "munged does not start"
    started_munge=1
fi
daemons=()
stop_daemons() {
    scancel --full --signal=KILL --partition=check 2>/dev/null || true
    [ ${#daemons[@]} -eq 0 ] || kill "${daemons[@]}" 2>/dev/null || true
    sleep 1
    pkill -9 -f 'slurmstepd: \[' 2>/dev/null || true
    [ -z "$started_munge" ] || pkill -x munged 2>/dev/null || true
}
trap stop_daemons EXIT
slurmctld -D -i >/dev/null 2>&1 &
daemons+=($!)
slurmd -D >/dev/null 2>&1 &
daemons+=($!)
for _ in $(seq 60); do
    sinfo -h -o %t 2>/dev/null | grep -qx idle && break
    sleep 1
done
sinfo -h -o %t | grep -qx idle || skip "the node did not come up (see $work/slurmd.log)"
echo "slurm: one node $host, $cpus CPUs, files in $work"

# Wait until no task of the job is pending or running.
wait_job() {
    while [ -n "$(squeue -h -j "$1" 2>/dev/null)" ]; do sleep 2; done
}
# The state and exit code SLURM keeps for task JOB_K.
task_end() {
    scontrol show job "$1" | tr ' ' '\n' | grep -E '^(JobState|ExitCode)=' | paste -sd' '
}
# Send SIGTERM to task JOB_K as a preemption does, once it has printed LINE.
preempt() {
    local task=$1 log=$2 line=$3
    for _ in $(seq 300); do
        [ -f "$log" ] && grep -q "$line" "$log" && break
        sleep 0.2
    done
    grep -q "$line" "$log" || fail "task $task never printed '$line' (see $log)"
    # scancel may answer "try again later" when the task ends while it retries; the
    # task's own output says whether the signal arrived.
    scancel --full --signal=TERM "$task" 2>/dev/null || true
}

cd "$repo"
export COATI=$coati RESULTS=$work/results

# The nightly: four shards, task 1 preempted, rerun with sbatch --array=1, merged.
job=$(sbatch --parsable --chdir="$repo" --output="$work/nightly-%A_%a.out" scripts/slurm/nightly.sbatch)
preempt "${job}_1" "$work/nightly-${job}_1.out" "regress: "
wait_job "$job"
grep -q "interrupted by SIGTERM" "$work/nightly-${job}_1.out" || fail "the preempted task did not say it was interrupted"
echo "nightly: task 1 preempted: $(task_end "${job}_1"); $(grep 'interrupted by SIGTERM' "$work/nightly-${job}_1.out")"
[ ! -e "$RESULTS/shard-1.json" ] || fail "the preempted task left $RESULTS/shard-1.json"
if "$coati" merge "$RESULTS"/shard-*.json --results "$work/nightly.json" 2>"$work/merge-incomplete.err"; then
    fail "merge accepted the set without shard 1"
fi
echo "nightly: merge of 3 shards refused: $(tail -1 "$work/merge-incomplete.err")"
rerun=$(sbatch --parsable --array=1 --chdir="$repo" --output="$work/nightly-%A_%a.out" scripts/slurm/nightly.sbatch)
wait_job "$rerun"
"$coati" merge "$RESULTS"/shard-*.json --results "$work/nightly.json" >"$work/merge.out" 2>&1 \
    || fail "merge of the recovered set failed: $(tail -3 "$work/merge.out")"
summary=$(grep -E '^[0-9]+ runs: ' "$work/merge.out")
echo "nightly: after sbatch --array=1: $summary"
case $summary in
    *" 0 regressed"*) ;;
    *) fail "the merged nightly has regressions: $summary" ;;
esac

# A robust batch: four shards of 2000 trials of seed12's prioritized plan, task 2
# preempted and requeued, merged and compared with one machine's report.
"$coati" plan scenarios/seed12.toml --planner prioritized -o "$work/seed12.plan.json" >/dev/null 2>&1
args=(scenarios/seed12.toml "$work/seed12.plan.json" --trials 2000 --seed 7 --delay 0.02:1-5)
# Exit 1 is the verdict (some trials touch), not a failure of the run.
status=0
"$coati" robust "${args[0]}" --plan "${args[1]}" "${args[@]:2}" --report "$work/robust-one.json" >/dev/null 2>&1 || status=$?
[ "$status" -le 1 ] || fail "coati robust on one machine exited $status"
job=$(sbatch --parsable --chdir="$repo" --open-mode=append --output="$work/robust-%A_%a.out" scripts/slurm/robust.sbatch "${args[@]}")
preempt "${job}_2" "$work/robust-${job}_2.out" "robust: "
for _ in $(seq 150); do
    scontrol show job "${job}_2" | grep -qE 'JobState=(FAILED|COMPLETED|CANCELLED)' && break
    sleep 0.2
done
[ ! -e "$RESULTS/robust-2.json" ] || fail "the preempted robust task left $RESULTS/robust-2.json"
grep -q "interrupted by SIGTERM" "$work/robust-${job}_2.out" || fail "the preempted robust task did not say it was interrupted"
echo "robust: task 2 preempted: $(task_end "${job}_2"); $(grep 'interrupted by SIGTERM' "$work/robust-${job}_2.out")"
scontrol requeue "${job}_2"
# SLURM holds a requeued task for two minutes before it may start again; start it now.
scontrol update JobId="${job}_2" StartTime=now >/dev/null 2>&1 || true
wait_job "$job"
status=0
"$coati" merge "$RESULTS"/robust-*.json --results "$work/robust-merged.json" >/dev/null 2>&1 || status=$?
[ "$status" -le 1 ] || fail "coati merge of the robust shards exited $status"
cmp "$work/robust-one.json" "$work/robust-merged.json" || fail "the merged robust report differs from one machine's"
echo "robust: after scontrol requeue, the merge of 4 shards equals one machine's report byte for byte ($(wc -c <"$work/robust-one.json") bytes)"
echo "slurm check passed"
