"""Checks that everything an SVG draws lies inside its own width x height.

Usage: svg_inside.py RSVG_CONVERT FILE.svg...

Each file is rendered by rsvg-convert (real font metrics, so text widths are
measured, not estimated) on a canvas 400 px larger each way, with the same
user coordinates (the plots have no viewBox): any painted pixel outside the
original box is something the original size cuts off.  The box itself must
hold painted pixels (the render is not blank)."""
import re
import subprocess
import sys
import tempfile

from PIL import Image

PAD = 400
rsvg, files = sys.argv[1], sys.argv[2:]
bad = 0
for path in files:
    svg = open(path).read()
    m = re.search(r'<svg[^>]*\swidth="([\d.]+)"\s+height="([\d.]+)"', svg)
    assert m and "viewBox" not in svg[:m.end()], path + ": expected width, height, no viewBox"
    w, h = float(m.group(1)), float(m.group(2))
    big = svg[:m.start(1)] + "%g" % (w + PAD) + svg[m.end(1):m.start(2)] + "%g" % (h + PAD) \
        + svg[m.end(2):]
    with tempfile.NamedTemporaryFile(suffix=".svg", mode="w") as f, \
            tempfile.NamedTemporaryFile(suffix=".png") as png:
        f.write(big)
        f.flush()
        subprocess.run([rsvg, "-o", png.name, f.name], check=True)
        img = Image.open(png.name).convert("RGBA")
    px = img.load()
    W, H = img.size

    def painted(x, y):
        r, g, b, a = px[x, y]
        return a > 0 and (r, g, b) != (255, 255, 255)

    out = [(x, y) for x in range(W) for y in range(H)
           if (x >= w or y >= h) and painted(x, y)]
    inside = sum(painted(x, y) for x in range(int(w)) for y in range(int(h)))
    if out:
        xs, ys = [p[0] for p in out], [p[1] for p in out]
        print("%s (%g x %g): %d painted pixels outside, up to x %d, y %d"
              % (path, w, h, len(out), max(xs), max(ys)))
        bad += 1
    if inside == 0:
        print("%s: nothing drawn" % path)
        bad += 1
sys.exit(1 if bad else 0)
