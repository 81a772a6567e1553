#!/bin/sh
# persona animate on flite speech: the voice's energy is on by default and --no-voice-energy turns it
# off (their jawOpen curves differ, both in [0, 1]); --closure-weight takes effect and is range-checked;
# --no-voice-energy needs audio; an empty script is an error. Usage: cli_animate_test.sh PERSONA_BINARY WORK_DIR
set -u
persona=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
text="Bob bought a map of the bay from a vendor."
flite -voice slt -t "$text" -o "$dir/line.wav" || fail "flite"

# The largest jawOpen (the first column of that name: the 46 units come before the ARKit weights).
peak_jaw() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "jawOpen") { c = i; break } next }
           { if ($c > m) m = $c; if ($c < 0 || $c > 1) bad = 1 } END { if (bad) print "out-of-range"; else print m }' "$1"
}
"$persona" animate --audio "$dir/line.wav" --text "$text" --out "$dir/energy.csv" || fail "animate exited $?"
"$persona" animate --audio "$dir/line.wav" --text "$text" --no-voice-energy --out "$dir/plain.csv" ||
  fail "animate --no-voice-energy exited $?"
e=$(peak_jaw "$dir/energy.csv")
p=$(peak_jaw "$dir/plain.csv")
echo "peak jawOpen: $e with the voice's energy, $p without"
test "$e" != "out-of-range" && test "$p" != "out-of-range" || fail "a coefficient outside [0, 1]"
test "$e" != "$p" || fail "the voice's energy changed nothing"
"$persona" animate --audio "$dir/line.wav" --text "$text" --closure-weight 1 --out "$dir/w1.csv" ||
  fail "--closure-weight 1 exited $?"
cmp -s "$dir/w1.csv" "$dir/energy.csv" && fail "--closure-weight changed nothing"

# Usage errors are exit code 2 and write nothing.
"$persona" animate --audio "$dir/line.wav" --text "$text" --closure-weight 0.5 --out "$dir/bad.csv" 2> /dev/null
test $? -eq 2 || fail "--closure-weight 0.5: exit code"
"$persona" align --audio "$dir/line.wav" --text "$text" --out "$dir/a.json" || fail "align exited $?"
"$persona" animate --alignment "$dir/a.json" --no-voice-energy --out "$dir/bad.csv" 2> /dev/null
test $? -eq 2 || fail "--no-voice-energy without --audio: exit code"
test ! -e "$dir/bad.csv" || fail "output written despite the usage error"
# An empty script (a dialogue table's empty line) is an error, exit code 1, not recognition.
"$persona" align --audio "$dir/line.wav" --text "" --out "$dir/empty.json" 2> /dev/null
test $? -eq 1 || fail "align --text '': exit code"
: > "$dir/empty.txt"
"$persona" animate --audio "$dir/line.wav" --text-file "$dir/empty.txt" --out "$dir/empty.csv" 2> /dev/null
test $? -eq 1 || fail "animate with an empty --text-file: exit code"
test ! -e "$dir/empty.json" && test ! -e "$dir/empty.csv" || fail "output written for an empty script"
echo "cli animate: ok"
