#!/bin/sh
# Submits a dialogue library to Slurm as an array of N shards and a job that merges their reports
# into OUT_DIR/report.json once every shard has ended (afterany: a shard with failed lines still
# reports them). Prints the two job ids. --wait: returns when the merge job ends, with its exit code
# (0 when every line of the library succeeded).
#
#   samples/slurm/submit.sh [--wait] PERSONA MANIFEST OUT_DIR N [sbatch options...]
set -eu
wait_flag=""
if [ "${1:-}" = "--wait" ]; then wait_flag="--wait"; shift; fi
if [ $# -lt 4 ]; then
  echo "usage: $0 [--wait] PERSONA MANIFEST OUT_DIR N [sbatch options...]" >&2
  exit 2
fi
persona="$1"; manifest="$2"; out_dir="$3"; n="$4"; shift 4
here="$(cd "$(dirname "$0")" && pwd)"
mkdir -p "$out_dir"
array=$(sbatch --parsable --array="1-$n" --output="$out_dir/slurm-%A_%a.log" \
  --export=ALL,PERSONA="$persona",MANIFEST="$manifest",OUT_DIR="$out_dir" "$@" "$here/persona_batch_array.sh")
echo "array job $array: $n shards of $manifest"
reports=""
k=1
while [ "$k" -le "$n" ]; do reports="$reports $out_dir/report-$k.json"; k=$((k + 1)); done
rc=0
# shellcheck disable=SC2086
merge=$(sbatch --parsable $wait_flag --dependency="afterany:$array" --output="$out_dir/slurm-merge-%j.log" "$@" \
  --wrap="'$persona' batch --merge-reports $reports --out '$out_dir/report.json'") || rc=$?
echo "merge job ${merge%%;*}: $out_dir/report.json"
exit "$rc"
