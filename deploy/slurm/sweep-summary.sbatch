#!/usr/bin/env bash
# The summary of a greyhound-sim sweep once every point's merge succeeded
# (submitted by submit-sweep.sh):
#
#   sbatch --dependency=afterok:MERGE_JOBS sweep-summary.sbatch OUT SWEEP ARGUMENT...
#
# Writes OUT/sweep.csv, .json, .md, .png and .html from the points' folders.
#SBATCH --job-name=greyhound-sweep-summary
#SBATCH --cpus-per-task=1
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: sbatch sweep-summary.sbatch OUT SWEEP ARGUMENT..." >&2
    exit 2
fi
out=$1
shift
exec "${GREYHOUND_SIM:-greyhound-sim}" sweep "$@" --out "$out" --summarise
