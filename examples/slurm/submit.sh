#!/bin/bash
# Submits the shard array, then the merge, which starts once every task has succeeded and is cancelled if one
# fails. Run it from the directory holding problems/; extra arguments go to the merge's sbatch (e.g. --wait).
set -euo pipefail
array=$(sbatch --parsable "$(dirname "$0")/study_array.sbatch")
echo "submitted array job $array" >&2
sbatch --parsable --job-name=gain-study-merge --output=slurm-%j-merge.out \
    --dependency="afterok:$array" --kill-on-invalid-dep=yes "$@" \
    --wrap 'posture-opt study merge shards/* --out out/gain-study/study'
