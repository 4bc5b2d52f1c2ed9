#!/usr/bin/env bash
# Merges the shards of a migu suite once the array is done. Submit with
#   sbatch --dependency=afterok:ARRAY_JOB_ID docs/slurm/merge.sbatch RESULTS OUT.json [REPORT.html]
#SBATCH --job-name=migu-merge
#SBATCH --output=migu-merge-%j.out
set -euo pipefail
results=$1 out=$2 report=${3:-}
"${MIGU:-migu}" suite merge "$results"/shard-* --out "$out" ${report:+--report "$report"}
