#!/bin/bash
# A robust batch as a SLURM array of N shards. Submit from the repository's root with the
# scenario, the plan and any options of `coati robust` except --shard and --results:
#
#   sbatch scripts/slurm/robust.sbatch scenarios/seed12.toml plan.json --trials 100000 --delay 0.02:1-5
#   coati merge results/robust-*.json --results robust.json   # when all ended
#
# The merged report is byte for byte the one `coati robust ... --report` writes on one
# machine. A task whose trials touch exits 1 (the verdict; SLURM shows it FAILED) after
# writing its shard; a stopped task exits 143 and writes none. A lost task K is rerun as
# for the nightly (scripts/slurm/nightly.sbatch): `scontrol requeue JOBID_K`, or
# `sbatch --array=K` with the same arguments; N is fixed here for the same reason. COATI
# and RESULTS as there.
#SBATCH --job-name=coati-robust
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --mem=256M
set -euo pipefail
N=4
coati=${COATI:-coati}
results=${RESULTS:-results}
k=$SLURM_ARRAY_TASK_ID
mkdir -p "$results"
scenario=$1 plan=$2
shift 2
exec "$coati" robust "$scenario" --plan "$plan" "$@" --shard $((k + 1))/$N --results "$results/robust-$k.json"
