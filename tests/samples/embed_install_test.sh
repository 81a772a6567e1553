#!/usr/bin/env bash
# samples/embed against an installed persona, the way a game engine uses it: install the build into a
# scratch prefix, build the sample there with find_package(persona) and once with pkg-config, then run
# it on lavapipe with the validation layer on a flite line and look at what it wrote.
#   embed_install_test.sh <persona-build-dir> <persona-source-dir>
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: $0 <persona-build-dir> <persona-source-dir>" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
source=$(cd "$2" && pwd)
tmp=$(mktemp -d)
# Kept on failure, for the logs and frames.
cleanup() {
  local rc=$?
  if [[ $rc -eq 0 ]]; then rm -rf "$tmp"; else echo "embed_install_test: failed; see $tmp" >&2; fi
}
trap cleanup EXIT

export VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
prefix=$tmp/prefix

step() { echo "== $*"; }

step "install into a scratch prefix"
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
test -f "$prefix/include/persona/persona.h"

step "build samples/embed with find_package(persona)"
cmake -S "$source/samples/embed" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_FLAGS=-Werror > "$tmp/configure.log"
cmake --build "$tmp/build" > "$tmp/build.log"
embed=$tmp/build/embed
test -x "$embed"

step "build it once more with pkg-config"
# The .pc file lies in <libdir>/pkgconfig; libdir is lib or lib/<multiarch> depending on the build.
pc=$(find "$prefix" -name persona.pc -print -quit)
test -n "$pc"
# persona.pc finds its prefix from where it lies, so the scratch prefix needs nothing more.
flags=$(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs persona vulkan stb)
# shellcheck disable=SC2086  # the flags are words
cc -std=c11 -Wall -Wextra -Wpedantic -Werror "$source/samples/embed/embed.c" -o "$tmp/embed_pkgconfig" $flags -lm -pthread
LD_LIBRARY_PATH=$(dirname "$(find "$prefix" -name 'libpersona.so*' -print -quit)") "$tmp/embed_pkgconfig" --help > /dev/null

step "speech"
line="The quick brown fox jumps over the lazy dog."
flite -voice slt -t "$line" -o "$tmp/line.wav"

step "render the line with validation on (any message fails)"
PERSONA_EMBED_VALIDATION=1 VK_LOADER_LAYERS_ENABLE='*validation' VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation \
  "$embed" "$tmp/line.wav" "$tmp/frames" --script "$line" --width 256 --height 256 | tee "$tmp/run.log"
grep -q "^embed: 0 validation message(s)" "$tmp/run.log"

step "the frames: all written, the first not empty, one in the middle of the speech unlike the first"
python3 - "$tmp/line.wav" "$tmp/frames" <<'PY'
import os, struct, sys, wave, zlib

def decode_png(path):
    """RGBA8 pixels of an 8-bit, non-interlaced RGBA PNG (what stb_image_write writes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    at, idat = 8, b""
    while at < len(data):
        n, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, colour, interlace) == (8, 6, 0), f"{path}: not 8-bit RGBA"
        elif kind == b"IDAT":
            idat += body
        at += 12 + n
    raw, stride, bpp = zlib.decompress(idat), w * 4, 4
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, b"".join(rows)

def differing(x, y):
    """Pixels whose colour differs by more than 8 levels in some channel."""
    return sum(1 for i in range(0, len(x), 4) if max(abs(x[i + k] - y[i + k]) for k in range(3)) > 8)

wav_path, frames_dir = sys.argv[1], sys.argv[2]
with wave.open(wav_path) as w:
    seconds = w.getnframes() / w.getframerate()
names = sorted(n for n in os.listdir(frames_dir) if n.startswith("frame_") and n.endswith(".png"))
expected = int(-(-(seconds + 0.5) * 30 // 1))  # the sample's default: the line plus half a second
assert len(names) == expected, f"{len(names)} frames, expected {expected}"
assert names[0] == "frame_0000.png" and names[-1] == f"frame_{expected - 1:04d}.png", names

w, h, first = decode_png(os.path.join(frames_dir, names[0]))
background = first[:4] * (w * h)
covered = differing(first, background)
print(f"first frame: {covered} of {w * h} pixels are not the background")
assert covered > w * h // 20, "the first frame is (nearly) empty: the camera does not see the head"

middle = names[int(seconds / 2 * 30)]
_, _, mid = decode_png(os.path.join(frames_dir, middle))
changed = differing(first, mid)
print(f"{middle} (the middle of the line): {changed} pixels differ from the first frame")
assert changed >= 20, "the face does not move while the line is spoken"
PY

step "unpaced, a fixed number of frames, from a stereo 22.05 kHz WAV with a chunk the reader does not know"
python3 - "$tmp/line.wav" "$tmp/stereo.wav" <<'PY'
import struct, sys, wave
with wave.open(sys.argv[1]) as w:
    rate, mono = w.getframerate(), w.readframes(w.getnframes())
samples = struct.unpack(f"<{len(mono) // 2}h", mono)
step = rate / 22050  # nearest-sample resampling is enough here
stereo = [s for i in range(int(len(samples) / step)) for s in (samples[int(i * step)], -samples[int(i * step)])]
data = struct.pack(f"<{len(stereo)}h", *stereo)
fmt = struct.pack("<HHIIHH", 1, 2, 22050, 22050 * 4, 4, 16)
odd = b"persona"  # 7 bytes: the chunk is padded to an even size
body = b"WAVE" + b"LIST" + struct.pack("<I", len(odd)) + odd + b"\0" + b"fmt " + struct.pack("<I", 16) + fmt
body += b"data" + struct.pack("<I", len(data)) + data
open(sys.argv[2], "wb").write(b"RIFF" + struct.pack("<I", len(body)) + body)
PY
"$embed" "$tmp/stereo.wav" "$tmp/unpaced" --unpaced --frames 8 --width 64 --height 48 > "$tmp/unpaced.log"
grep -q "22050 Hz, 2 channel(s)" "$tmp/unpaced.log"
test "$(find "$tmp/unpaced" -name 'frame_*.png' | wc -l)" -eq 8

step "bad input is refused"
printf 'RIFF\x04\x00\x00\x00WAVE' > "$tmp/empty.wav"
if "$embed" "$tmp/empty.wav" "$tmp/none" 2> "$tmp/refused.log"; then
  echo "a WAV without fmt/data was accepted" >&2
  exit 1
fi
grep -q "no 'fmt ' or no 'data' chunk" "$tmp/refused.log"

echo "embed_install_test: ok"
