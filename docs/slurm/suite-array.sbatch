#!/usr/bin/env bash
# One shard of a migu suite per array task. Submit with
#   sbatch --array=1-8 docs/slurm/suite-array.sbatch SUITE RESULTS [SUITE FLAGS...]
# Every task writes its runs' results into RESULTS/shard-K; resubmitting the same array skips
# runs that already have a result. MIGU names the program (default: migu on the PATH).
#SBATCH --job-name=migu-suite
#SBATCH --cpus-per-task=1
#SBATCH --output=migu-suite-%A_%a.out
set -euo pipefail
suite=$1 results=$2
shift 2
"${MIGU:-migu}" suite "$suite" "$@" \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
  --results "$results/shard-${SLURM_ARRAY_TASK_ID}" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}"
