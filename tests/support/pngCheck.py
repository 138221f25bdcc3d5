#!/usr/bin/env python3
# pngCheck.py WIDTH HEIGHT FILE...: each FILE is a PNG of WIDTH x HEIGHT pixels that shows something: at
# least 16 colours, and at least 2 % of its pixels differ from the colour of its top-left corner (the
# background). Decoded with the standard library only (8-bit RGB or RGBA, as ParaView writes them).
# Prints one line per file; exit 1 when any fails.
import struct
import sys
import zlib


def pixels(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour = header[:4]
    if depth != 8 or colour not in (2, 6):
        raise ValueError("bit depth %d, colour type %d: not 8-bit RGB(A)" % (depth, colour))
    channels = 3 if colour == 2 else 4
    raw, stride = zlib.decompress(idat), width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1:start + 1 + stride])
        for x in range(stride):
            left = line[x - channels] if x >= channels else 0
            up = previous[x]
            corner = previous[x - channels] if x >= channels else 0
            if kind == 1:
                line[x] = (line[x] + left) & 255
            elif kind == 2:
                line[x] = (line[x] + up) & 255
            elif kind == 3:
                line[x] = (line[x] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                line[x] = (line[x] + (left if pa <= pb and pa <= pc else up if pb <= pc else corner)) & 255
        rows.append(bytes(line))
        previous = line
    return width, height, [bytes(r[x:x + 3]) for r in rows for x in range(0, stride, channels)]


def main():
    width, height = int(sys.argv[1]), int(sys.argv[2])
    failed = 0
    for path in sys.argv[3:]:
        try:
            w, h, image = pixels(path)
        except (OSError, ValueError, zlib.error, struct.error, TypeError) as e:
            print("BAD %s: %s" % (path, e))
            failed += 1
            continue
        background = image[0]
        drawn = sum(1 for p in image if p != background) / float(len(image))
        colours = len(set(image))
        verdict = "OK" if (w, h) == (width, height) and colours >= 16 and drawn >= 0.02 else "BAD"
        failed += verdict == "BAD"
        print("%s %s: %dx%d, %d colours, %.1f %% drawn" % (verdict, path, w, h, colours, 100 * drawn))
    sys.exit(1 if failed else 0)


main()
