#!/bin/bash
# One shard of the gain study per array task: SLURM_ARRAY_TASK_ID selects it (no --shard needed), each writes
# its own folder under shards/. The grid has 6 runs, so 3 tasks of 2; for a larger grid raise --array.
#SBATCH --job-name=gain-study
#SBATCH --array=0-2
#SBATCH --cpus-per-task=2
#SBATCH --output=slurm-%A_%a.out
posture-opt study problems/gain-study.json --threads "$SLURM_CPUS_PER_TASK" --quiet \
    --out "shards/$SLURM_ARRAY_TASK_ID"
