#!/bin/sh
# The dialogue-library benchmark (docs/perf.md "Batch"): N flite lines of 2-5 s (the 110 sentences of
# bench/speech_eval/sentences.txt, voices slt and kal16, spoken at five rates), then
#   1. persona batch over all of them, one process (start-up once), --jobs J;
#   2. the first C of them through one `persona animate` process each, for comparison.
# Prints lines, audio seconds, wall seconds and x real time of both.
#   library_bench.sh PERSONA WORK_DIR [N=1000] [C=50] [J=cores]
set -eu
persona="$1"; dir="$2"; n="${3:-1000}"; compare="${4:-50}"; jobs="${5:-$(nproc)}"
here="$(cd "$(dirname "$0")" && pwd)"
sentences="$here/../speech_eval/sentences.txt"
mkdir -p "$dir/lib"
manifest="$dir/lib/lines.tsv"
if [ ! -s "$manifest" ] || [ "$(wc -l < "$manifest")" -ne "$n" ]; then
  : > "$manifest"
  i=0
  for stretch in 1.0 0.8 1.25 0.9 1.1; do
    for voice in slt kal16; do
      grep -v '^#' "$sentences" | grep -v '^$' | while read -r s; do
        echo "$voice $stretch $s"
      done
    done
  done | while read -r voice stretch s; do
    i=$((i + 1))
    [ "$i" -gt "$n" ] && break
    flite -voice "$voice" --setf duration_stretch="$stretch" -t "$s" -o "$dir/lib/line$i.wav"
    printf 'line%d.wav\t%s\n' "$i" "$s" >> "$manifest"
  done
fi
lines=$(wc -l < "$manifest")
rm -rf "$dir/out"
start=$(date +%s.%N)
"$persona" --log-level warn batch --manifest "$manifest" --out-dir "$dir/out" --jobs "$jobs" > "$dir/batch.txt"
end=$(date +%s.%N)
# report.json's keys are sorted: the total "audio_s" comes first, then each line's in manifest order.
audio_of() { grep -o '"audio_s": [0-9.]*' "$dir/out/report.json" | awk -v skip="$1" -v n="$2" \
  'NR > skip && NR <= skip + n { sum += $2 } END { printf "%.1f", sum }'; }
rate() { awk -v a="$1" -v t0="$2" -v t1="$3" 'BEGIN { printf "%.1f s wall, %.2fx real time", t1 - t0, a / (t1 - t0) }'; }
echo "batch: $lines lines, $(audio_of 0 1) s of audio, --jobs $jobs, whole process: $(rate "$(audio_of 0 1)" "$start" "$end")"
grep "real time" "$dir/batch.txt"
head -n "$compare" "$manifest" > "$dir/compare.tsv"
start=$(date +%s.%N)
while IFS="$(printf '\t')" read -r a s; do
  "$persona" --log-level warn animate --audio "$dir/lib/$a" --text "$s" --out "$dir/animate.json"
done < "$dir/compare.tsv"
end=$(date +%s.%N)
echo "one animate process per line: $compare lines, $(audio_of 1 "$compare") s of audio: $(rate "$(audio_of 1 "$compare")" "$start" "$end")"
