#!/usr/bin/python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Print the colour of pixels of a PNG (for the rendered-pixel checks of the
figure tests, where a data check cannot say what the picture shows), and
whether the file is complete (its IEND chunk present, every chunk whole).

usage: png_pixel.py FILE [X Y ...]   (X from the left, Y from the top, pixels)
       png_pixel.py --whole FILE...
Prints one 'R G B' line per point; exit 1 if the file is not a complete
8-bit RGB or RGBA PNG (every chunk whole with its CRC, the image data
inflating to its full size, the IEND chunk).  Without points only that
check (fast: no unfiltering, no numpy imported); --whole: that check of
every FILE, exit 1 at the first that fails.  Only numpy and zlib: no
imaging library needed.
"""
import struct
import sys
import zlib


def read_png(path, pixels=True, rows=None):
    """The image as an (h, w, 3) array (rows past `rows` left 0: filters
    run top-down, so the rows above the last one wanted are enough)."""
    d = open(path, "rb").read()
    if d[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, hdr, end = 8, [], None, False
    while pos + 12 <= len(d):
        n, = struct.unpack(">I", d[pos:pos + 4])
        kind = d[pos + 4:pos + 8]
        if pos + 12 + n > len(d):
            raise ValueError("truncated chunk")
        body = d[pos + 8:pos + 8 + n]
        if zlib.crc32(kind + body) != struct.unpack(">I", d[pos + 8 + n:pos + 12 + n])[0]:
            raise ValueError("bad chunk CRC")
        pos += 12 + n
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            end = True
            break
    if not end or hdr is None:
        raise ValueError("no IEND chunk (truncated)")
    w, h, depth, ctype, _, _, interlace = hdr
    if depth != 8 or ctype not in (2, 6) or interlace:
        raise ValueError("unsupported PNG (depth %d, colour type %d)" % (depth, ctype))
    ch = 3 if ctype == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    st = w * ch
    if len(raw) != h * (st + 1):
        raise ValueError("image data %d bytes, want %d" % (len(raw), h * (st + 1)))
    if not pixels:
        return None
    import numpy as np  # pylint: disable=import-outside-toplevel (the whole-file check needs none)
    img = np.zeros((h, st), dtype=np.int64)
    prev = np.zeros(st, dtype=np.int64)
    for y in range(h if rows is None else min(h, rows)):
        f = raw[y * (st + 1)]
        line = np.frombuffer(raw, np.uint8, st, y * (st + 1) + 1).astype(np.int64)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 255
        elif f == 1:
            cur = line.reshape(w, ch).cumsum(axis=0).reshape(st) & 255
        else:
            cur = [0] * st
            ln, pv = line.tolist(), prev.tolist()
            for x in range(st):
                a = cur[x - ch] if x >= ch else 0
                b = pv[x]
                if f == 3:
                    p = (a + b) >> 1
                else:
                    c = pv[x - ch] if x >= ch else 0
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (ln[x] + p) & 255
            cur = np.array(cur, dtype=np.int64)
        img[y] = cur
        prev = cur
    return img.reshape(h, w, ch)[:, :, :3]


def main(argv):
    if len(argv) > 2 and argv[1] == "--whole":
        for path in argv[2:]:
            try:
                read_png(path, False)
            except (OSError, ValueError, zlib.error) as e:
                sys.stderr.write("png_pixel.py: %s: %s\n" % (path, e))
                return 1
        return 0
    if len(argv) < 2 or len(argv) % 2:
        sys.stderr.write(__doc__)
        return 2
    try:
        ys = [int(round(float(v))) for v in argv[3::2]]
        img = read_png(argv[1], len(argv) > 2, max(ys) + 1 if ys else None)
    except (OSError, ValueError, zlib.error) as e:
        sys.stderr.write("png_pixel.py: %s: %s\n" % (argv[1], e))
        return 1
    for i in range(2, len(argv), 2):
        x, y = int(round(float(argv[i]))), int(round(float(argv[i + 1])))
        print("%d %d %d" % tuple(img[y, x]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
