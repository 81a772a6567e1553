#!/bin/sh
# persona animate's --format: the format follows --out's extension unless --format names it (the same
# bytes either way); arkit-csv writes Live Link Face's header and one row per frame; gltf writes a .glb;
# bad names, extensions and avatars are refused with their exit codes and write nothing.
# Usage: cli_export_test.sh PERSONA_BINARY WORK_DIR
set -u
persona=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
cat > "$dir/a.json" <<'JSON'
{"phones": [{"phone": "SIL", "start": 0.0, "end": 0.2}, {"phone": "AA", "start": 0.2, "end": 0.5},
            {"phone": "M", "start": 0.5, "end": 0.6}, {"phone": "SIL", "start": 0.6, "end": 0.9}]}
JSON
animate() { "$persona" --log-level warn animate --alignment "$dir/a.json" "$@"; }

animate --out "$dir/f.json" || fail "animate .json exited $?"
animate --out "$dir/f.csv" || fail "animate .csv exited $?"
animate --format json --out "$dir/f.txt" || fail "--format json exited $?"
cmp -s "$dir/f.json" "$dir/f.txt" || fail "--format json differs from the .json by extension"
animate --format csv --out "$dir/f.data" || fail "--format csv exited $?"
cmp -s "$dir/f.csv" "$dir/f.data" || fail "--format csv differs from the .csv by extension"
head -c 11 "$dir/f.csv" | grep -q '^frame,time,' || fail "the frames CSV lost its header"

# ARKit CSV: an explicit --format wins over the .csv extension.
animate --format arkit-csv --out "$dir/llf.csv" || fail "--format arkit-csv exited $?"
header=$(head -n 1 "$dir/llf.csv")
case "$header" in
  Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft,*,TongueOut,HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll) ;;
  *) fail "ARKit CSV header: $header" ;;
esac
frames=$(($(wc -l < "$dir/f.csv") - 1))
rows=$(($(wc -l < "$dir/llf.csv") - 1))
test "$rows" -eq "$frames" || fail "ARKit CSV has $rows rows for $frames frames"
# Line 17 is frame 15 = 0.5 s at 30 fps; every row has 63 cells and BlendShapeCount 61; the jaw opens.
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "JawOpen") c = i; next }
         NF != 63 || $2 != 61 { bad = 1 } $c > peak { peak = $c }
         NR == 17 && $1 != "00:00:00:15.000" { bad = 1 }
         END { exit (bad || c == 0 || peak < 0.1) }' "$dir/llf.csv" || fail "ARKit CSV rows"

# glTF by the .glb extension and by --format.
animate --out "$dir/f.glb" || fail "animate .glb exited $?"
test "$(head -c 4 "$dir/f.glb")" = "glTF" || fail "not a binary glTF"
animate --format gltf --out "$dir/g.bin" || fail "--format gltf exited $?"
cmp -s "$dir/f.glb" "$dir/g.bin" || fail "--format gltf differs from the .glb by extension"

# Refusals: exit 2 (usage) for an unknown --format, 1 for what cannot be written, 3 for a missing avatar.
animate --format fbx --out "$dir/bad1.fbx" 2> /dev/null
test $? -eq 2 || fail "--format fbx: exit code"
animate --out "$dir/bad2.xyz" 2> /dev/null
test $? -eq 1 || fail "--out .xyz: exit code"
animate --format gltf --out "$dir/bad3.gltf" 2> /dev/null
test $? -eq 1 || fail "--format gltf into .gltf: exit code"
animate --out "$dir/bad4.glb" --avatar "$dir/no-such-avatar.glb" 2> /dev/null
test $? -eq 3 || fail "a missing avatar: exit code"
for f in bad1.fbx bad2.xyz bad3.gltf bad4.glb; do test ! -e "$dir/$f" || fail "$f written despite the error"; done
echo "cli export: ok"
