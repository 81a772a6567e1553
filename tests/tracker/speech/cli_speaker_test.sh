#!/bin/sh
# persona speaker -> align --speaker, end to end on flite speech; bad profiles give their exit codes.
# Usage: cli_speaker_test.sh PERSONA_BINARY WORK_DIR
set -u
persona=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
n=0
while IFS= read -r line; do
  n=$((n + 1))
  flite -voice slt -t "$line" -o "$dir/line$n.wav" || fail "flite"
  printf 'line%s.wav\t%s\n' "$n" "$line" >> "$dir/lines.tsv"
done <<'LINES'
Keep your head down and follow me through the old mill.
We have three hours until the caravan leaves the valley.
Bring the lantern closer so I can read what is written here.
The storm is getting worse, so we should find shelter soon.
LINES
flite -voice slt -t "Please close the window before the rain comes in." -o "$dir/test.wav" || fail "flite"

"$persona" speaker --lines "$dir/lines.tsv" --out "$dir/profile.json" || fail "speaker exited $?"
grep -q '"format": "persona-speaker-profile"' "$dir/profile.json" || fail "no profile written"
grep -q '"lines": 4' "$dir/profile.json" || fail "not every line used"
"$persona" align --audio "$dir/test.wav" --mode recognize --speaker "$dir/profile.json" --out "$dir/a.json" ||
  fail "align --speaker exited $?"
grep -q '"phones"' "$dir/a.json" || fail "no alignment written"

# A missing profile is exit code 3, a broken one 1 (command.h); neither writes an alignment.
"$persona" align --audio "$dir/test.wav" --speaker "$dir/none.json" --out "$dir/b.json"
test $? -eq 3 || fail "missing profile: exit code"
echo '{"format": "persona-speaker-profile", "version": 1, "lines": 1, "frames": 5, "mllr": "1 3 13 0"}' > "$dir/bad.json"
"$persona" animate --audio "$dir/test.wav" --speaker "$dir/bad.json" --out "$dir/b.csv"
test $? -eq 1 || fail "broken profile: exit code"
test ! -e "$dir/b.json" && test ! -e "$dir/b.csv" || fail "output written despite the error"
# A list line without a script is a usage mistake of the list, reported with its line number.
printf 'line1.wav\n' > "$dir/badlist.tsv"
"$persona" speaker --lines "$dir/badlist.tsv" --out "$dir/p2.json" > "$dir/err.txt" 2>&1
test $? -eq 1 && grep -q 'badlist.tsv:1' "$dir/err.txt" || fail "bad list line"
echo "cli speaker: ok"
