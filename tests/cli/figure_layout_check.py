#!/usr/bin/env python3
"""The layout of sjacert's figures as a browser renders them: legends and labels outside the data,
labels beside their markers and never crossed by a line, no text over another.

  figure_layout_check.py check CHROMIUM FIGURE_DIR...   every *.svg of the directories
  figure_layout_check.py selftest CHROMIUM FIGURE_DIR   the check must reject doctored copies

The SVGs are put inline into one page that headless chromium lays out; a script of this test (the
figures have none) measures every text's rendered box (getBoundingClientRect, i.e. real glyph
extents), every line's points and every white box in page pixels, and writes them into the DOM,
which --dump-dom returns.  The checks, per figure:
  - the frame is the box of the long black horizontal and vertical lines (the plot's border);
  - a text inside the frame must sit on a white box (a guard level's label, a "diverged at"
    note) or be a point symbol (PLplot draws those as one-glyph texts); every other text (legend entries, marker labels, notes, titles, ticks) lies outside
    the frame: the legend is not over the data;
  - no line crosses a text (a marker label beside its dashed line, not along it), except the
    white-boxed texts' own box edges;
  - no two texts overlap (on one line; see texts_overlap).
Exit 0 when every figure passes, 1 otherwise (naming the figure and the text), 77 without chromium.
"""
import html
import json
import os
import re
import subprocess
import sys
import tempfile

SHRINK = 1.5  # px: glyph boxes touch their neighbours' at the edges; overlaps beyond this count

SCRIPT = r"""
<script>
const out = [];
for (const div of document.querySelectorAll('div[data-file]')) {
  const svg = div.querySelector('svg');
  const rect = (r) => [r.left, r.top, r.right, r.bottom];
  const texts = [...svg.querySelectorAll('text')].map(t => ({s: t.textContent, r: rect(t.getBoundingClientRect())}))
                 .filter(t => t.s.trim() !== '');
  const lines = [], boxes = [];
  for (const p of svg.querySelectorAll('polyline')) {
    const m = p.getScreenCTM();
    const pts = [...p.points].map(q => { const v = new DOMPoint(q.x, q.y).matrixTransform(m); return [v.x, v.y]; });
    const stroke = (p.getAttribute('stroke') || '').toUpperCase(), fill = (p.getAttribute('fill') || '').toUpperCase();
    if (stroke === 'NONE' && fill === '#FFFFFF') boxes.push(rect(p.getBoundingClientRect()));
    else if (stroke !== 'NONE' && stroke !== '') lines.push({stroke, pts});
  }
  out.push({file: div.dataset.file, w: svg.getBoundingClientRect().width, h: svg.getBoundingClientRect().height,
            texts, lines, boxes});
}
document.getElementById('geometry').textContent = JSON.stringify(out);
</script>
"""


def fail(message):
    sys.stderr.write("figure layout: " + message + "\n")
    sys.exit(1)


def measure(chromium, figures):
    """figures: [(name, svg text)] -> the geometry of each, as laid out by chromium."""
    body = []
    for name, svg in figures:
        svg = re.sub(r"^<\?xml[^>]*>\s*", "", svg)
        svg = re.sub(r"<!DOCTYPE[^>]*>\s*", "", svg, flags=re.DOTALL)
        body.append(f'<div data-file="{html.escape(name)}">{svg}</div>')
    page = ("<!DOCTYPE html><html><head><meta charset='utf-8'><style>body{margin:0} div{display:block}"
            "</style></head><body>" + "\n".join(body) + "<pre id='geometry'></pre>" + SCRIPT + "</body></html>")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "figures.html")
        with open(path, "w", encoding="utf-8") as f:
            f.write(page)
        p = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                            "--window-size=1600,1200", "--dump-dom", "file://" + path],
                           capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        fail(f"chromium exited {p.returncode}: {p.stderr[-2000:]}")
    m = re.search(r"<pre id=\"geometry\">(.*?)</pre>", p.stdout, re.DOTALL)
    if not m or not m.group(1).strip():
        fail("chromium returned no geometry")
    return json.loads(html.unescape(m.group(1)))


def inside(r, box, tol=0.5):
    return r[0] >= box[0] - tol and r[1] >= box[1] - tol and r[2] <= box[2] + tol and r[3] <= box[3] + tol


def overlap(a, b, shrink=SHRINK):
    return min(a[2], b[2]) - max(a[0], b[0]) > shrink and min(a[3], b[3]) - max(a[1], b[1]) > shrink


def texts_overlap(a, b):
    """Two texts collide when their boxes overlap across more than 40 % of the lower one's height
    (a box holds the font's whole line height, superscripts included, so two labels stacked at a
    corner touch boxes while their ink stays apart) and by more than SHRINK horizontally."""
    wide = min(a[2], b[2]) - max(a[0], b[0])
    tall = min(a[3], b[3]) - max(a[1], b[1])
    return wide > SHRINK and tall > 0.4 * min(a[3] - a[1], b[3] - b[1])


def segment_hits_rect(p, q, r):
    """Whether segment pq passes through the interior of rectangle r (Liang-Barsky clipping)."""
    x0, y0, x1, y1 = r[0] + SHRINK, r[1] + SHRINK, r[2] - SHRINK, r[3] - SHRINK
    if x1 <= x0 or y1 <= y0:
        return False
    dx, dy = q[0] - p[0], q[1] - p[1]
    t0, t1 = 0.0, 1.0
    for pk, qk in ((-dx, p[0] - x0), (dx, x1 - p[0]), (-dy, p[1] - y0), (dy, y1 - p[1])):
        if pk == 0:
            if qk < 0:
                return False
        else:
            t = qk / pk
            if pk < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 > t1:
                return False
    return True


def frame_of(g):
    """The plot frame: the box of the black axis-parallel lines longer than a third of the figure."""
    xs, ys = [], []
    for line in g["lines"]:
        if line["stroke"] != "#000000" or len(line["pts"]) != 2:
            continue
        (ax, ay), (bx, by) = line["pts"]
        if abs(ay - by) < 0.5 and abs(ax - bx) > g["w"] / 3:
            ys.append(ay); xs += [ax, bx]
        elif abs(ax - bx) < 0.5 and abs(ay - by) > g["h"] / 3:
            xs.append(ax); ys += [ay, by]
    if len(xs) < 2 or len(ys) < 2:
        return None
    return [min(xs), min(ys), max(xs), max(ys)]


def is_point_glyph(t):
    """PLplot draws point symbols (crosses, dots) as one-character texts."""
    s = t["s"].strip()
    return len(s) == 1 and not s.isalnum()


def problems_of(g):
    out = []
    frame = frame_of(g)
    if frame is None:
        return ["no plot frame found"]
    interior = [frame[0] + 1, frame[1] + 1, frame[2] - 1, frame[3] - 1]
    boxed = []
    for t in g["texts"]:
        if is_point_glyph(t):
            boxed.append(t)  # a data point drawn as a glyph (PLplot's plpoin): part of the data
            continue
        on_box = any(inside(t["r"], b, 1.0) for b in g["boxes"])
        if on_box:
            boxed.append(t)
        elif overlap(t["r"], interior):
            out.append(f"text '{t['s']}' lies over the data (inside the frame, not on a white box)")
    for t in g["texts"]:
        if t in boxed:
            continue  # its white box hides what runs under it
        for line in g["lines"]:
            pts = line["pts"]
            if any(segment_hits_rect(pts[i], pts[i + 1], t["r"]) for i in range(len(pts) - 1)):
                out.append(f"text '{t['s']}' is crossed by a line ({line['stroke']})")
                break
    texts = g["texts"]
    for i in range(len(texts)):
        for j in range(i + 1, len(texts)):
            if is_point_glyph(texts[i]) and is_point_glyph(texts[j]):
                continue  # two data points drawn on each other
            if texts_overlap(texts[i]["r"], texts[j]["r"]):
                out.append(f"texts '{texts[i]['s']}' and '{texts[j]['s']}' overlap")
    return out


def figures_in(dirs):
    found = []
    for d in dirs:
        for name in sorted(os.listdir(d)):
            if name.endswith(".svg"):
                with open(os.path.join(d, name), encoding="utf-8") as f:
                    # The last two components name the figure (review/figures/x.svg).
                    where = os.path.normpath(d).split(os.sep)[-2:]
                    found.append((os.path.join(*where, name), f.read()))
    if not found:
        fail(f"no SVG figure in {dirs}")
    return found


def check(chromium, dirs):
    figures = figures_in(dirs)
    bad = []
    for g in measure(chromium, figures):
        bad += [f"{g['file']}: {p}" for p in problems_of(g)]
    if bad:
        fail(f"{len(bad)} problem(s):\n  " + "\n  ".join(bad[:40]))
    print(f"{len(figures)} figures laid out cleanly")


def selftest(chromium, d):
    """Negative controls: each doctored figure must be rejected for its reason."""
    figures = figures_in([d])
    name, svg = next((n, s) for n, s in figures if "envelope_epsilon" in n or "fig4_error_norm" in n)
    texts = list(re.finditer(r'<text\b[^>]*transform="matrix\(([^)]*)\)"', svg))
    if len(texts) < 3:
        fail(f"{name}: too few texts to doctor")
    g = measure(chromium, [(name, svg)])[0]
    if problems_of(g):
        fail(f"{name}: the undoctored figure already fails: {problems_of(g)}")
    frame = frame_of(g)
    # A text moved to the middle of the frame (as a legend drawn over the data would be): the
    # SVG's group flips y (matrix(1 0 0 -1 0 H)), so the text's own matrix takes flipped y.
    vb = re.search(r'viewBox="0 0 ([0-9.]+) ([0-9.]+)"', svg)
    H = float(vb.group(2))
    unit = float(vb.group(1)) / g["w"]  # SVG units per page pixel (the figure is sized in pt)
    cx, cy = 0.5 * (frame[0] + frame[2]) * unit, H - 0.5 * (frame[1] + frame[3]) * unit
    last = texts[-1]
    moved = svg[:last.start(1)] + f"1 0 0 -1 {cx:.2f} {cy:.2f}" + svg[last.end(1):]
    # The first text placed on the second (overlap), and a line drawn through a text.
    first, second = texts[0], texts[1]
    onto = svg[:first.start(1)] + second.group(1) + svg[first.end(1):]
    t = [v * unit for v in g["texts"][0]["r"]]
    crossed = svg.replace("</svg>", f'<polyline stroke="#FF0000" fill="none" points="{t[0] - 5:.1f},{H - 0.5 * (t[1] + t[3]):.1f} '
                                    f'{t[2] + 5:.1f},{H - 0.5 * (t[1] + t[3]):.1f}" transform="matrix(1 0 0 -1 0 {H})"/></svg>')
    doctored = [("moved", moved, "over the data"), ("onto", onto, "overlap"), ("crossed", crossed, "crossed by a line")]
    results = measure(chromium, [(f"{name}:{k}", s) for k, s, _ in doctored])
    for (kind, _, reason), g in zip(doctored, results):
        found = problems_of(g)
        if not any(reason in p for p in found):
            fail(f"{name} doctored ({kind}) was not rejected for '{reason}': {found}")
    print(f"{name}: the three doctored copies are rejected")


def main(argv):
    if len(argv) < 4 or argv[1] not in ("check", "selftest"):
        sys.stderr.write(__doc__)
        return 2
    chromium = argv[2]
    if chromium == "none" or not os.access(chromium, os.X_OK):
        sys.stderr.write("chromium is not installed: skipped\n")
        return 77
    if argv[1] == "check":
        check(chromium, argv[3:])
    else:
        selftest(chromium, argv[3])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
