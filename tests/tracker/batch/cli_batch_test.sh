#!/bin/sh
# persona batch through the CLI: exit code 1 when a line fails (its report says which), 0 when every
# line succeeds (and on a resumed run), 2 for a bad shard, 3 for a missing manifest or avatar; the report
# files; the animation in each of --format's types.
persona="$1"
dir="$2"
rm -rf "$dir" && mkdir -p "$dir" || exit 1
flite -voice slt -t "The birch canoe slid on the smooth planks." -o "$dir/a.wav" || exit 1
printf 'a.wav\tThe birch canoe slid on the smooth planks.\n' > "$dir/good.tsv"
printf 'a.wav\tThe birch canoe slid on the smooth planks.\nmissing.wav\tHello.\n' > "$dir/broken.tsv"
"$persona" batch --manifest "$dir/good.tsv" --out-dir "$dir/good" --format csv || { echo "good manifest: exit $?"; exit 1; }
test -s "$dir/good/a.csv" && test -s "$dir/good/a.alignment.json" && test -s "$dir/good/report.json" \
  && test -s "$dir/good/report.md" || { echo "outputs missing"; exit 1; }
"$persona" batch --manifest "$dir/good.tsv" --out-dir "$dir/good" --format csv --resume > "$dir/resume.txt" \
  || { echo "resume: exit $?"; exit 1; }
grep -q '| skipped | 1 |' "$dir/resume.txt" || { cat "$dir/resume.txt"; echo "not skipped"; exit 1; }
# The animate/track exports: a glTF animation of the reference head (a binary glTF: "glTF" magic), and
# Live Link Face's CSV (its Timecode column first).
"$persona" batch --manifest "$dir/good.tsv" --out-dir "$dir/gltf" --format gltf || { echo "gltf: exit $?"; exit 1; }
test "$(head -c 4 "$dir/gltf/a.glb")" = "glTF" || { echo "a.glb is not a binary glTF"; exit 1; }
"$persona" batch --manifest "$dir/good.tsv" --out-dir "$dir/arkit" --format arkit-csv || { echo "arkit-csv: exit $?"; exit 1; }
head -c 8 "$dir/arkit/a.csv" | grep -q '^Timecode' || { head -2 "$dir/arkit/a.csv"; echo "not Live Link Face's columns"; exit 1; }
"$persona" batch --manifest "$dir/good.tsv" --out-dir "$dir/x" --format gltf --avatar "$dir/none.glb"; rc=$?
test $rc -eq 3 || { echo "a missing avatar: exit $rc, not 3"; exit 1; }
"$persona" batch --manifest "$dir/broken.tsv" --out-dir "$dir/broken"; rc=$?
test $rc -eq 1 || { echo "broken manifest: exit $rc, not 1"; exit 1; }
grep -q '"status": "error"' "$dir/broken/report.json" || { echo "no error in the report"; exit 1; }
test -s "$dir/broken/a.json" || { echo "the good line of a broken manifest was not written"; exit 1; }
"$persona" batch --manifest "$dir/good.tsv" --out-dir "$dir/x" --shard 3/2; rc=$?
test $rc -eq 2 || { echo "bad shard: exit $rc, not 2"; exit 1; }
"$persona" batch --manifest "$dir/none.tsv" --out-dir "$dir/x"; rc=$?
test $rc -eq 3 || { echo "missing manifest: exit $rc, not 3"; exit 1; }
echo "persona batch: exit codes and outputs as documented"
