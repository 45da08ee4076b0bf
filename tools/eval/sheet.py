"""A figure sheet from pictures: each cropped (fractions of its size), brought to one height,
laid out left to right in rows of COLUMNS, the whole scaled, written optimised.

usage: sheet.py OUT.png COLUMNS PICTURE... [--crop L,T,R,B] [--height H] [--scale S]
--crop: the part of every picture kept, as fractions (default 0,0,1,1); --height: every picture
at this height (default the first one's, after the crop); --scale: the sheet's final size (default 1).
"""
import sys
from PIL import Image


def main():
    args, opts = [], {"--crop": "0,0,1,1", "--height": None, "--scale": "1"}
    argv = sys.argv[1:]
    while argv:
        a = argv.pop(0)
        if a in opts:
            opts[a] = argv.pop(0)
        else:
            args.append(a)
    out, columns, paths = args[0], int(args[1]), args[2:]
    l, t, r, b = (float(x) for x in opts["--crop"].split(","))
    cells = []
    for p in paths:
        im = Image.open(p).convert("RGB")
        w, h = im.size
        cells.append(im.crop((int(l * w), int(t * h), int(r * w), int(b * h))))
    height = int(opts["--height"]) if opts["--height"] else cells[0].size[1]
    cells = [c if c.size[1] == height else c.resize((int(c.size[0] * height / c.size[1]), height), Image.LANCZOS) for c in cells]
    rows = [cells[i:i + columns] for i in range(0, len(cells), columns)]
    sheet = Image.new("RGB", (max(sum(c.size[0] for c in row) for row in rows), height * len(rows)), "white")
    for k, row in enumerate(rows):
        x = 0
        for c in row:
            sheet.paste(c, (x, k * height))
            x += c.size[0]
    s = float(opts["--scale"])
    if s != 1:
        sheet = sheet.resize((int(sheet.size[0] * s), int(sheet.size[1] * s)), Image.LANCZOS)
    sheet.save(out, optimize=True)
    print(f"wrote {out} ({sheet.size[0]}x{sheet.size[1]})")


main()
