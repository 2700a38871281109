#!/usr/bin/env python3
"""Checks a modeler screenshot without image libraries (zlib and struct only).

  check_png.py SHOT.png WIDTH HEIGHT bg:X,Y ... model:X,Y ...

bg:X,Y    the pixel shows the background: the renderer's vertical gradient from
          (0.82, 0.86, 0.92) at the top to (0.55, 0.58, 0.63) at the bottom (linear RGB,
          sRGB-encoded), within 4 levels of 255
model:X,Y the pixel shows the model: some channel differs from the background there by
          more than 24 levels
Exits 1 with a message for the first check that fails.
"""
import struct
import sys
import zlib


def read_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG file")
    pos, idat, w, h, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                sys.exit(f"{path}: only 8-bit RGB/RGBA is read here")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 3 if ctype == 2 else 4
    raw, stride = zlib.decompress(idat), w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):  # undo the row filter (PNG spec section 9)
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return w, h, lambda x, y: tuple(rows[y][x * bpp:x * bpp + 3])


def srgb(c):
    c = min(max(c, 0.0), 1.0)
    return 255 * (12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055)


def background(y, h):
    t = 1 - (y + 0.5) / h
    top, bottom = (0.82, 0.86, 0.92), (0.55, 0.58, 0.63)
    return tuple(srgb(b + (a - b) * t) for a, b in zip(top, bottom))


def main():
    path, want_w, want_h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    w, h, px = read_png(path)
    if (w, h) != (want_w, want_h):
        sys.exit(f"{path}: {w}x{h}, wanted {want_w}x{want_h}")
    for spec in sys.argv[4:]:
        kind, xy = spec.split(":")
        x, y = (int(round(float(v))) for v in xy.split(","))
        got, bg = px(x, y), background(y, h)
        diff = max(abs(g - b) for g, b in zip(got, bg))
        if kind == "bg" and diff > 4:
            sys.exit(f"{path}: pixel ({x}, {y}) is {got}, not the background {tuple(round(v) for v in bg)}")
        if kind == "model" and diff <= 24:
            sys.exit(f"{path}: pixel ({x}, {y}) is {got}, the background's colour: no model there")
    print(f"ok   {path}: {len(sys.argv) - 4} pixel checks")


if __name__ == "__main__":
    main()
