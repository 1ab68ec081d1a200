"""report.html in a real browser (issue 16): Debian's headless Chromium
renders the pages of a `flexcms run` (one Ham four-bar case and its sweep
page) to PNG, and the picture is checked with PIL: the page is not blank,
and every plot the page inlines was drawn.  A plot's frame is a black
rectangle (src/base/fx_plot.c) and nothing else on the page draws a black
(or grey) horizontal line 200 px long, so the count of such lines is twice the count
of plots that rendered.

Usage: report_browser.py FLEXCMS GMSH CHROMIUM STUDIES_DIR OUTDIR"""
import os
import re
import shutil
import subprocess
import sys

from PIL import Image, ImageChops

fx, gmsh, chromium, studies, out = sys.argv[1:6]
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
fails = 0


def check(cond, what):
    global fails
    print(("ok   " if cond else "FAIL ") + what)
    fails += not cond


d = os.path.join(out, "run")
r = subprocess.run([fx, "run", os.path.join(studies, "ham-fourbar", "pipeline.yaml"), "-o", d,
                    "--gmsh", gmsh, "-q"], capture_output=True, text=True)
check(r.returncode == 0, "flexcms run exits 0 (%s)" % r.stderr.strip()[-300:])


def frame_lines(png):
    """Rows of the picture holding a run of >= 200 dark pixels (a frame
    edge drawn anti-aliased over two rows is grey), rows next to each other
    counted once."""
    im = Image.open(png).convert("RGB")
    w, h = im.size
    lum = im.convert("L")
    # dark and grey (a blue or red curve that runs flat is not a frame)
    spread = im.convert("HSV").split()[1]
    dark = Image.eval(lum, lambda v: 255 if v < 150 else 0)
    grey = Image.eval(spread, lambda v: 255 if v < 40 else 0)
    dark = ImageChops.multiply(dark, grey).tobytes()
    rows = [y for y in range(h) if b"\xff" * 200 in dark[y * w:(y + 1) * w]]
    return sum(1 for i, y in enumerate(rows) if i == 0 or y != rows[i - 1] + 1), lum


for page in ("scale=1/report.html", "report.html"):
    html = os.path.join(d, page)
    nsvg = len(re.findall(r'<span class="plot"><svg', open(html).read()))
    png = os.path.join(out, page.replace("/", "_") + ".png")
    prof = os.path.join(out, "profile")
    cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           "--user-data-dir=" + prof, "--screenshot=" + png, "--window-size=1280,9000",
           "file://" + os.path.abspath(html)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, HOME=out))
    check(r.returncode == 0 and os.path.exists(png),
          "%s: chromium renders it (%s)" % (page, r.stderr.strip()[-300:]))
    if not os.path.exists(png):
        continue
    lines, im = frame_lines(png)
    hist = im.histogram()
    dark = sum(hist[:200]) / float(im.size[0] * im.size[1])
    top = im.crop((0, 0, im.size[0], 200)).histogram()
    check(dark > 0.002 and sum(top[:200]) > 500,
          "%s: not blank (%.2f %% of the pixels drawn, the title at the top)" % (page, 100 * dark))
    check(nsvg >= 2 and lines == 2 * nsvg,
          "%s: every plot drawn (%d inline plots, %d frame edges)" % (page, nsvg, lines))
print("report_browser: %d failed" % fails)
sys.exit(1 if fails else 0)
