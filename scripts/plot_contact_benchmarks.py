#!/usr/bin/env python3
"""Draws the oblique-impact curves of Chung and Ooi's benchmark (tests 4 and 5) from the CSV that
examples/impact_benchmarks writes, as SVG files for docs/contact_benchmarks.md:

    ./build/examples/impact_benchmarks /tmp/curves.csv > /tmp/benchmarks.md
    python3 scripts/plot_contact_benchmarks.py /tmp/curves.csv docs/img

rebound_angle.svg (rebound against incidence angle), spin.svg (spin against incidence, with the sliding
solution) and psi.svg (Psi2 against Psi1, with the gross-sliding line and the reversal features of Maw,
Barber and Fawcett's theory). Plain SVG, no plotting library; each file is written to a temporary name and
renamed."""
import csv
import math
import os
import sys

W, H = 640, 420
LEFT, RIGHT, TOP, BOTTOM = 70, 20, 30, 60
# grey-safe: each series differs in dash pattern as well as colour
STYLES = {
    ("hertz_mindlin", "thesis"): ("#1f4e9c", ""),
    ("hertz_mindlin", "mindlin"): ("#c0392b", "6,3"),
    ("hooke", "thesis"): ("#2e8b57", "2,3"),
    ("hooke", "mindlin"): ("#8e44ad", "8,3,2,3"),
}


def esc(text):
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def nice_ticks(lo, hi, n=6):
    span = hi - lo
    step = 10 ** math.floor(math.log10(span / n))
    for m in (1, 2, 5, 10):
        if span / (m * step) <= n:
            step *= m
            break
    t = math.ceil(lo / step) * step
    out = []
    while t <= hi + 1e-9 * span:
        out.append(round(t, 10))
        t += step
    return out


def plot(path, title, xlabel, ylabel, series, xr, yr, extra=None):
    """series: list of (label, colour, dash, [(x, y)]); extra: list of (label, colour, dash, [(x, y)]) drawn thin."""
    x0, x1 = xr
    y0, y1 = yr
    pw, ph = W - LEFT - RIGHT, H - TOP - BOTTOM

    def sx(x):
        return LEFT + (x - x0) / (x1 - x0) * pw

    def sy(y):
        return TOP + (1.0 - (y - y0) / (y1 - y0)) * ph

    rows = len([s for s in series + (extra or []) if s[0]])
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H + 20 * rows}" '
           f'viewBox="0 0 {W} {H + 20 * rows}" font-family="sans-serif" font-size="12">',
           '<rect width="100%" height="100%" fill="white"/>',
           f'<text x="{W / 2}" y="18" text-anchor="middle" font-size="14">{esc(title)}</text>']
    for t in nice_ticks(x0, x1):
        out.append(f'<line x1="{sx(t):.1f}" y1="{TOP}" x2="{sx(t):.1f}" y2="{TOP + ph}" stroke="#ddd"/>')
        out.append(f'<text x="{sx(t):.1f}" y="{TOP + ph + 16}" text-anchor="middle">{t:g}</text>')
    for t in nice_ticks(y0, y1):
        out.append(f'<line x1="{LEFT}" y1="{sy(t):.1f}" x2="{LEFT + pw}" y2="{sy(t):.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{LEFT - 6}" y="{sy(t) + 4:.1f}" text-anchor="end">{t:g}</text>')
    out.append(f'<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
    out.append(f'<text x="{LEFT + pw / 2}" y="{TOP + ph + 36}" text-anchor="middle">{esc(xlabel)}</text>')
    out.append(f'<text x="16" y="{TOP + ph / 2}" text-anchor="middle" transform="rotate(-90 16 {TOP + ph / 2})">{esc(ylabel)}</text>')
    legend_y = H + 4
    for width, group in ((2.0, series), (1.0, extra or [])):
        for label, colour, dash, pts in group:
            inside = [(x, y) for x, y in pts if x0 <= x <= x1 and y0 <= y <= y1]
            if len(inside) > 1:
                d = " ".join(f"{'M' if k == 0 else 'L'}{sx(x):.1f},{sy(y):.1f}" for k, (x, y) in enumerate(inside))
                dash_attr = f' stroke-dasharray="{dash}"' if dash else ""
                out.append(f'<path d="{d}" fill="none" stroke="{colour}" stroke-width="{width}"{dash_attr}/>')
            elif len(inside) == 1:
                x, y = inside[0]
                out.append(f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="4" fill="{colour}"/>')
            if not label:
                continue
            dash_attr = f' stroke-dasharray="{dash}"' if dash else ""
            out.append(f'<line x1="{LEFT}" y1="{legend_y}" x2="{LEFT + 30}" y2="{legend_y}" stroke="{colour}" stroke-width="{width}"{dash_attr}/>')
            out.append(f'<text x="{LEFT + 36}" y="{legend_y + 4}">{esc(label)}</text>')
            legend_y += 20
    out.append("</svg>")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(tmp, path)


def main():
    if len(sys.argv) != 3:
        print("usage: plot_contact_benchmarks.py CURVES.csv OUTDIR", file=sys.stderr)
        return 2
    rows = {}
    with open(sys.argv[1]) as f:
        for r in csv.DictReader(f):
            rows.setdefault((r["law"], r["tangential_stiffness"]), []).append({k: (v if k in ("law", "tangential_stiffness") else float(v))
                                                                              for k, v in r.items()})
    if not rows:
        print(f"plot_contact_benchmarks: no rows in {sys.argv[1]}", file=sys.stderr)
        return 1
    os.makedirs(sys.argv[2], exist_ok=True)
    label = {("hertz_mindlin", "thesis"): "Hertz, k_t of eq. 2.55 (thesis)", ("hertz_mindlin", "mindlin"): "Hertz, k_t of Mindlin",
             ("hooke", "thesis"): "Hooke, k_t of eq. 2.55", ("hooke", "mindlin"): "Hooke, k_t of Mindlin"}
    series = lambda fx, fy: [(label[k], *STYLES[k], [(fx(r), fy(r)) for r in v]) for k, v in rows.items()]
    any_rows = next(iter(rows.values()))
    plot(os.path.join(sys.argv[2], "rebound_angle.svg"), "Rebound angle of alumina on a rigid plane (test 4)", "incidence angle [deg]",
         "rebound angle [deg]", series(lambda r: r["incidence_deg"], lambda r: r["rebound_deg"]), (0, 90), (0, 90))
    plot(os.path.join(sys.argv[2], "spin.svg"), "Spin after the impact (test 4)", "incidence angle [deg]", "angular velocity [rad/s]",
         series(lambda r: r["incidence_deg"], lambda r: r["spin_rad_s"]), (0, 90), (0, 800),
         extra=[("gross sliding throughout (impulse solution)", "#555", "1,2", [(r["incidence_deg"], r["spin_sliding_rad_s"]) for r in any_rows])])
    e, nu = 0.98, 0.23
    chi = 2 * (1 - nu) / (2 - nu)
    slide = 3.5 * chi * (1 + e)
    plot(os.path.join(sys.argv[2], "psi.svg"), "Psi2 against Psi1 (test 5)", "Psi1 (incidence)", "Psi2 (rebound of the contact point)",
         series(lambda r: r["psi1"], lambda r: r["psi2"]), (0, 12), (-2, 6),
         extra=[("gross sliding: Psi2 = Psi1 - 3.5 chi (1 + e)", "#555", "1,2", [(x, x - slide) for x in (slide, 12.0)]),
                ("Maw et al.'s theory: reversal for Psi1 1.7 to 6.1 (ends marked)", "#000", "", [(1.7, 0.0)]),
                ("", "#000", "", [(6.1, 0.0)]),
                ("Maw et al.'s theory: deepest Psi2 -1.36 (its Psi1 not given here)", "#000", "3,3", [(1.7, -1.36), (6.1, -1.36)])])
    return 0


if __name__ == "__main__":
    sys.exit(main())
