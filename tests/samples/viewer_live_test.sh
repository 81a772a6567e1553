#!/usr/bin/env bash
# The viewer's live paths under Xvfb on lavapipe with validation on, in real time: a file played with
# its sound, and the microphone as input. The machines that run the tests have no sound card, so ALSA's
# default device is made its null device (a HOME of our own with an .asoundrc): PortAudio opens it,
# plays into it and captures silence from it, which runs every line of the sound code but the
# loudspeaker. Then the errors: a camera that is not there, and (where the machine has no sound card
# at all) a microphone that is not there, each a clear message and exit code 3.
set -euo pipefail
viewer="$1"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/null-home" "$dir/empty-home"
printf 'pcm.!default { type null }\nctl.!default { type hw card 0 }\n' > "$dir/null-home/.asoundrc"
flite -voice slt -t "Father saw a large hot pot on the wall." -o "$dir/line.wav"
export PERSONA_VALIDATION=1
# The viewer's own exit code: xvfb-run can fail afterwards on its own ("problem while cleaning up
# temporary directory" when a viewer exits at once), which says nothing about the viewer.
run() {
  rm -f "$dir/code"
  xvfb-run -a -s "-screen 0 1280x800x24" bash -c '"$@"; echo $? > "'"$dir/code"'"' viewer \
    "$viewer" --width 640 --height 480 "$@" || true
  [[ -s "$dir/code" ]] || { echo "the viewer did not run under xvfb-run"; return 99; }
  return "$(cat "$dir/code")"
}
states() { sed -n 's/.*viewer: \([0-9]*\) face states.*/\1/p' "$1" | tail -1; }

# A file, played live with its sound for 4 s (the line is 2.7 s): every frame of the line is shown.
HOME="$dir/null-home" run --audio "$dir/line.wav" --seconds 4 > "$dir/file.log" 2>&1 || { cat "$dir/file.log"; exit 1; }
grep -q "sound out on 'default'" "$dir/file.log" || { cat "$dir/file.log"; echo "no sound output opened"; exit 1; }
n="$(states "$dir/file.log")"
echo "file with sound: $n face states"
[[ "${n:-0}" -ge 75 ]] || { cat "$dir/file.log"; echo "too few face states: ${n:-none}"; exit 1; }

# The microphone (ALSA's null device: silence, held to real time) for 3 s: states keep coming.
HOME="$dir/null-home" run --mic --seconds 3 > "$dir/mic.log" 2>&1 || { cat "$dir/mic.log"; exit 1; }
grep -q "sound in on 'default'" "$dir/mic.log" || { cat "$dir/mic.log"; echo "no microphone opened"; exit 1; }
n="$(states "$dir/mic.log")"
echo "microphone: $n face states"
[[ "${n:-0}" -ge 30 ]] || { cat "$dir/mic.log"; echo "too few face states from the microphone: ${n:-none}"; exit 1; }

# No such camera: exit 3 with the camera named.
set +e
run --camera 97 --seconds 2 > "$dir/camera.log" 2>&1
code=$?
set -e
[[ $code -eq 3 ]] || { cat "$dir/camera.log"; echo "a missing camera gave exit code $code, not 3"; exit 1; }
grep -qi "camera" "$dir/camera.log" || { cat "$dir/camera.log"; echo "the camera error does not say camera"; exit 1; }

# No microphone: only provable where there is no sound card at all.
if ! ls /dev/snd/pcm* >/dev/null 2>&1; then
  set +e
  HOME="$dir/empty-home" run --mic --seconds 2 > "$dir/nomic.log" 2>&1
  code=$?
  set -e
  [[ $code -eq 3 ]] || { cat "$dir/nomic.log"; echo "a missing microphone gave exit code $code, not 3"; exit 1; }
  grep -q "no audio input device" "$dir/nomic.log" || { cat "$dir/nomic.log"; exit 1; }
fi
echo "viewer live paths: ok"
