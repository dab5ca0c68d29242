#!/usr/bin/env bash
# Submits a greyhound-sim sweep to Slurm: every point of the sweep as SHARDS
# shards (job arrays of at most 1000 tasks, within Slurm's default
# MaxArraySize of 1001), one merge per point once every shard succeeded, and
# the sweep's summary (sweep.csv, .json, .md, .png, .html) once every merge
# did (--dependency=afterok). The sweep arguments are those of
# `greyhound-sim sweep` without --out (--scenario, --set, --vary, --with,
# --races, --seed). Prints the job ids.
#
#   deploy/slurm/submit-sweep.sh OUT SHARDS SWEEP ARGUMENT...
#
# Re-submitted with the same arguments, a point already complete for the
# same scenario, seeds and build is skipped by its shards and its merge (the
# sweep's resume rule), so only what is missing runs. sbatch options come
# from the environment (SBATCH_PARTITION, SBATCH_ACCOUNT, ...).
# The program is $GREYHOUND_SIM (default: greyhound-sim on PATH), the same
# build on every node.
set -euo pipefail
usage="usage: submit-sweep.sh OUT SHARDS SWEEP ARGUMENT... (e.g. --vary lure.target_separation=5:15:2.5 --races 1000)"
if [ $# -lt 3 ]; then
    echo "$usage" >&2
    exit 2
fi
out=$1 shards=$2
shift 2
prog=${GREYHOUND_SIM:-greyhound-sim}
if ! [[ $shards =~ ^[1-9][0-9]{0,5}$ ]]; then
    echo "submit-sweep.sh: SHARDS \`$shards\` is not a whole number in 1..=999999" >&2
    exit 2
fi
# The plan is validated and every folder made here, before anything is
# submitted: a bad point would fail every task on the cluster.
said=$("$prog" sweep "$@" --out "$out" --prepare-shards "$shards")
out=$(realpath "$out")
points=$(sed -n 's/^points \([0-9][0-9]*\)$/\1/p' <<<"$said")
if ! [[ $points =~ ^[1-9][0-9]*$ ]]; then
    echo "submit-sweep.sh: \`$prog sweep --prepare-shards\` said no point count: $said" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out/logs"
max=1000
tasks=$((points * shards))
shard_jobs=()
for ((offset = 0; offset < tasks; offset += max)); do
    n=$((tasks - offset < max ? tasks - offset : max))
    id=$(sbatch --parsable --array="0-$((n - 1))" --output="$out/logs/shard-$offset-%a.out" \
        "$here/sweep-shard.sbatch" "$out" "$shards" "$offset" "$@")
    shard_jobs+=("${id%%;*}")
done
after_shards=$(IFS=:; echo "${shard_jobs[*]}")
merge_jobs=()
for ((offset = 0; offset < points; offset += max)); do
    n=$((points - offset < max ? points - offset : max))
    id=$(sbatch --parsable --array="0-$((n - 1))" --dependency="afterok:$after_shards" \
        --output="$out/logs/merge-$offset-%a.out" "$here/sweep-merge.sbatch" "$out" "$shards" "$offset" "$@")
    merge_jobs+=("${id%%;*}")
done
after_merges=$(IFS=:; echo "${merge_jobs[*]}")
summary=$(sbatch --parsable --dependency="afterok:$after_merges" --output="$out/logs/summary.out" \
    "$here/sweep-summary.sbatch" "$out" "$@")
echo "points $points"
echo "shards ${shard_jobs[*]}"
echo "merges ${merge_jobs[*]}"
echo "summary ${summary%%;*}"
