#!/bin/bash
# The nightly suite as a SLURM array of N shards. Submit from the repository's root:
#
#   sbatch scripts/slurm/nightly.sbatch
#   coati merge results/shard-*.json --results nightly.json --junit nightly.xml   # when all ended
#
# A lost task K (0-based, the K of JOBID_K) is rerun with `scontrol requeue JOBID_K`, or
# with `sbatch --array=K scripts/slurm/nightly.sbatch`. N is written here, not read from
# SLURM_ARRAY_TASK_COUNT: that is the number of tasks of one submission, so it is 1 for
# `--array=K` and the task would run the whole suite as shard 1/1. Keep N and --array
# equal. COATI (default `coati`) and RESULTS (default `results`) may be set in the
# environment of sbatch.
#SBATCH --job-name=coati-nightly
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --mem=256M
set -euo pipefail
N=4
coati=${COATI:-coati}
results=${RESULTS:-results}
k=$SLURM_ARRAY_TASK_ID
mkdir -p "$results"
exec "$coati" regress --shard $((k + 1))/$N --out "$results/out-$k" --results "$results/shard-$k.json"
