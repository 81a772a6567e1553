#!/usr/bin/env python3
"""Mean absolute difference of two 8-bit PNGs (RGB or RGBA, not interlaced) over a box of the picture,
for tests of programs that write screenshots. Usage:
  png_compare.py A.png B.png [--box x0,y0,x1,y1 in fractions of the size] [--min-diff D] [--min-std S]
Exits 0 when the mean difference is at least D (default 0: only print it) and each picture's grey
standard deviation over the box is at least S (it is not empty); 1 otherwise; 2 for an unreadable file."""
import argparse
import struct
import sys
import zlib


def read_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError(f"{path}: only 8-bit RGB/RGBA, not interlaced")
    bpp = 3 if colour == 2 else 4
    raw, stride = zlib.decompress(idat), width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if kind == 1: line[i] = (line[i] + a) & 255
            elif kind == 2: line[i] = (line[i] + b) & 255
            elif kind == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, bpp, rows


def grey(rows, bpp, box):
    x0, y0, x1, y1 = box
    return [sum(rows[y][x * bpp:x * bpp + 3]) / 3.0 for y in range(y0, y1) for x in range(x0, x1)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--box", default="0,0,1,1")
    ap.add_argument("--min-diff", type=float, default=0.0)
    ap.add_argument("--min-std", type=float, default=0.0)
    args = ap.parse_args()
    try:
        wa, ha, bpa, ra = read_png(args.a)
        wb, hb, bpb, rb = read_png(args.b)
    except (OSError, ValueError, zlib.error, TypeError) as e:
        print(e, file=sys.stderr)
        return 2
    if (wa, ha) != (wb, hb):
        print(f"sizes differ: {wa}x{ha} and {wb}x{hb}", file=sys.stderr)
        return 1
    f = [float(v) for v in args.box.split(",")]
    box = (int(f[0] * wa), int(f[1] * ha), int(f[2] * wa), int(f[3] * ha))
    ga, gb = grey(ra, bpa, box), grey(rb, bpb, box)
    diff = sum(abs(p - q) for p, q in zip(ga, gb)) / len(ga)
    std = [(sum((v - sum(g) / len(g)) ** 2 for v in g) / len(g)) ** 0.5 for g in (ga, gb)]
    print(f"mean difference {diff:.3f}, grey standard deviation {std[0]:.2f} and {std[1]:.2f}")
    return 0 if diff >= args.min_diff and min(std) >= args.min_std else 1


if __name__ == "__main__":
    sys.exit(main())
