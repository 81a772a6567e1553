#!/bin/sh
# The speeds a user sees: one `persona align` process per file, in transcript and recognition mode,
# one decoding thread. Prints per file the decoding time over the audio (x real time), the
# start-up (audio, models, decoders) and the whole process's wall time, then the medians.
#   sh bench/speech_eval/per_file_cli.sh PERSONA [DIR] [N=6]
# N flite sentences of bench/speech_eval/sentences.txt (voices slt and kal16 in turn) are written to
# DIR (default: a temporary folder).
set -eu
persona=${1:?usage: per_file_cli.sh PERSONA [DIR] [N]}
dir=${2:-$(mktemp -d)}
n=${3:-6}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$dir"
i=0
grep -v '^#' "$here/sentences.txt" | grep -v '^$' | head -n "$n" > "$dir/scripts.txt"
while IFS= read -r s; do
  i=$((i + 1))
  voice=slt; [ $((i % 2)) -eq 0 ] && voice=kal16
  flite -voice "$voice" -t "$s" -o "$dir/s$i.wav"
done < "$dir/scripts.txt"

median() { sort -n | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else printf "%.3f\n", (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

for mode in transcript recognize; do
  : > "$dir/$mode.txt"
  i=0
  while IFS= read -r s; do
    i=$((i + 1))
    start=$(date +%s.%N)
    if [ "$mode" = transcript ]; then
      "$persona" align --threads 1 --audio "$dir/s$i.wav" --text "$s" --out "$dir/s$i.$mode.json" 2> "$dir/s$i.$mode.log"
    else
      "$persona" align --threads 1 --mode recognize --audio "$dir/s$i.wav" --out "$dir/s$i.$mode.json" 2> "$dir/s$i.$mode.log"
    fi
    end=$(date +%s.%N)
    # "... decoding took 0.10 s (0.027 x real time), start-up 0.14 s ..."
    line=$(grep 'decoding took' "$dir/s$i.$mode.log")
    xrt=$(printf '%s\n' "$line" | sed 's/.*(\([0-9.]*\) x real time).*/\1/')
    startup=$(printf '%s\n' "$line" | sed 's/.*start-up \([0-9.]*\) s.*/\1/')
    wall=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }')
    echo "$xrt $startup $wall" >> "$dir/$mode.txt"
    printf '%s s%d: decoding %s x real time, start-up %s s, process %.2f s\n' "$mode" "$i" "$xrt" "$startup" "$wall"
  done < "$dir/scripts.txt"
  printf '%s median: decoding %s x real time, start-up %s s, process %s s\n' "$mode" \
    "$(cut -d' ' -f1 "$dir/$mode.txt" | median)" "$(cut -d' ' -f2 "$dir/$mode.txt" | median)" \
    "$(cut -d' ' -f3 "$dir/$mode.txt" | median)"
done
