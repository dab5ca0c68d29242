#!/usr/bin/env bash
# The merge of one point of a greyhound-sim sweep, as one task of a job
# array held until every shard succeeded (submitted by submit-sweep.sh):
#
#   sbatch --array=0-N --dependency=afterok:SHARD_JOBS sweep-merge.sbatch OUT K OFFSET SWEEP ARGUMENT...
#
# Task T merges point OFFSET + T's K shards into OUT/points/<point>/ and
# records it complete (point.json), or does nothing when it is already.
#SBATCH --job-name=greyhound-sweep-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
if [ $# -lt 4 ]; then
    echo "usage: sbatch --array=0-N sweep-merge.sbatch OUT K OFFSET SWEEP ARGUMENT..." >&2
    exit 2
fi
out=$1 shards=$2 offset=$3
shift 3
if ! [[ $shards =~ ^[1-9][0-9]{0,5}$ && $offset =~ ^[0-9]{1,12}$ && ${SLURM_ARRAY_TASK_ID:-x} =~ ^[0-9]{1,6}$ ]]; then
    echo "sweep-merge.sbatch: K, OFFSET and SLURM_ARRAY_TASK_ID must be whole numbers" >&2
    exit 2
fi
point=$((offset + SLURM_ARRAY_TASK_ID))
exec "${GREYHOUND_SIM:-greyhound-sim}" sweep "$@" --out "$out" --point "$point" --merge "$shards"
