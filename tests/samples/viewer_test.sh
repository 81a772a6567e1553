#!/usr/bin/env bash
# The viewer under Xvfb on lavapipe with validation on: 45 frames at a fixed step of one frame's audio
# each, from a flite line; the screenshot at frame 2 (the mouth at rest) and at frame 24 (inside the
# line) must show the avatar (not an empty picture) with its mouth moved between them, and the viewer
# must exit 0 (it exits 1 on any validation message).
set -euo pipefail
viewer="$1"
compare="$2"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
flite -voice slt -t "Father saw a large hot pot on the wall." -o "$dir/line.wav"
PERSONA_VALIDATION=1 xvfb-run -a -s "-screen 0 1280x800x24" \
  "$viewer" --audio "$dir/line.wav" --text "Father saw a large hot pot on the wall." \
  --frames 45 --screenshot-at 2,24 --screenshot-prefix "$dir/shot" --width 800 --height 600
# The avatar fills the left of the window (the controls are on the right); the mouth is in its lower middle.
"$compare" "$dir/shot_2.png" "$dir/shot_24.png" --box 0.05,0.1,0.45,0.9 --min-std 5
"$compare" "$dir/shot_2.png" "$dir/shot_24.png" --box 0.15,0.5,0.4,0.85 --min-diff 3
