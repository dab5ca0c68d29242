#!/usr/bin/env bash
# One shard of one point of a greyhound-sim sweep, as one task of a job array
# (submitted by submit-sweep.sh):
#
#   sbatch --array=0-N sweep-shard.sbatch OUT K OFFSET SWEEP ARGUMENT...
#
# Task T (OFFSET + SLURM_ARRAY_TASK_ID) runs shard T % K + 1 of point T / K
# into OUT/shards/<point>/shard-I/, or nothing when the point is complete.
#SBATCH --job-name=greyhound-sweep-shard
#SBATCH --cpus-per-task=1
set -euo pipefail
if [ $# -lt 4 ]; then
    echo "usage: sbatch --array=0-N sweep-shard.sbatch OUT K OFFSET SWEEP ARGUMENT..." >&2
    exit 2
fi
out=$1 shards=$2 offset=$3
shift 3
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "sweep-shard.sbatch: not a job array task" >&2
    exit 2
fi
for pair in "K:$shards:^[1-9][0-9]{0,5}$" "OFFSET:$offset:^[0-9]{1,12}$" "SLURM_ARRAY_TASK_ID:$SLURM_ARRAY_TASK_ID:^[0-9]{1,6}$"; do
    IFS=: read -r name value pattern <<<"$pair"
    if ! [[ $value =~ $pattern ]]; then
        echo "sweep-shard.sbatch: $name \`$value\` is not a whole number" >&2
        exit 2
    fi
done
task=$((offset + SLURM_ARRAY_TASK_ID))
point=$((task / shards)) shard=$((task % shards + 1))
echo "point $point shard $shard/$shards on $(hostname)"
exec "${GREYHOUND_SIM:-greyhound-sim}" sweep "$@" --out "$out" --point "$point" --shard "$shard/$shards"
