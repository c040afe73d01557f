#!/usr/bin/env python3
"""Tables and the growth plot of issue 5 from scatter_scale_bench's JSON (python3 stdlib only).

Usage: scale_plot.py scale.json out.svg
Prints markdown tables (medians: ms per step, ns per body, bytes per body, ratios to scatter
on one thread) and writes an SVG of ns per body against N (log axis) for each method, spheres
and chains side by side, with the curve a cost growing as N log N would follow from scatter's
10^3-body point.
"""
import json
import math
import re
import sys
from collections import defaultdict

METHODS = [  # (key, label, colour)
    ("scatter/1", "scatter, 1 thread", "#1f77b4"),
    ("scatter/2", "scatter, 2 threads", "#17becf"),
    ("space/1", "scatter, ids in space order, 1 thread", "#9467bd"),
    ("fcl_tree", "FCL DynamicAABBTree", "#d62728"),
    ("fcl_array", "FCL DynamicAABBTree_Array", "#ff7f0e"),
    ("bullet", "Bullet btDbvtBroadphase", "#2ca02c"),
]
BODIES = {0: "spheres", 1: "12-sphere chains"}


def method_of(name):
    if name.startswith("BM_StepSpaceOrdered_Scatter"):
        threads = re.search(r"threads:(\d+)", name).group(1)
        return "space/1" if threads == "1" else None
    if name.startswith("BM_Step_Scatter"):
        return "scatter/" + re.search(r"threads:(\d+)", name).group(1)
    if "DynamicAABBTreeCollisionManager_Arrayd" in name:
        return "fcl_array"
    if "DynamicAABBTreeCollisionManagerd" in name:
        return "fcl_tree"
    if name.startswith("BM_Step_Bullet"):
        return "bullet"
    return None


def load(path):
    with open(path) as f:
        data = json.load(f)
    steps = defaultdict(dict)  # (body, n) -> method -> row
    overhead = []
    paired = []
    for b in data["benchmarks"]:
        if b.get("aggregate_name", "median") != "median" or b.get("run_type") == "iteration" and "aggregate_name" in b:
            continue
        name = b.get("run_name", b["name"])
        if name.startswith("BM_Overhead"):
            overhead.append((name, b))
            continue
        if name.startswith("BM_Paired_Step"):
            paired.append((name, b))
            continue
        m = method_of(name)
        if m is None:
            continue
        body = int(re.search(r"body:(\d+)", name).group(1))
        n = int(re.search(r"bodies:(\d+)", name).group(1))
        steps[(body, n)][m] = b
    return data.get("context", {}), steps, overhead, paired


def ms(row):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[row.get("time_unit", "ns")]
    return row["real_time"] * scale


def round_trips(row):
    # The cache line's round trip between CPUs 0 and 1 before and after the run's steps
    # (bench/core_round_trip.h): on the 2-vCPU VM, about 105 ns in its fast state and 320-440 in
    # its slow one.
    keys = [k for k in ("round_trip_ns", "round_trip_after_ns") if k in row]
    return ", ".join(f"{row[k]:.0f}" for k in keys) if keys else "-"


def markdown_table(out, title, columns, rows):
    out.append(f"\n{title}\n")
    out.append("| " + " | ".join(columns) + " |")
    out.append("|---" * len(columns) + "|")
    out.extend("| " + " | ".join(row) + " |" for row in rows)


def tables(steps, overhead, paired):
    out = []
    if paired:
        rows = []
        for name, b in paired:
            body = BODIES[int(re.search(r"body:(\d+)", name).group(1))]
            n = int(re.search(r"bodies:(\d+)", name).group(1))
            g = lambda k, fmt: fmt.format(b[k]) if k in b else "-"
            rows.append([body, f"{n:,}", g("scatter_1t_ms", "{:.2f}"), g("scatter_2t_ms", "{:.2f}"),
                         g("fcl_array_ms", "{:.1f}"), g("bullet_ms", "{:.1f}"),
                         g("fcl_array_over_1t", "{:.1f}x"), g("bullet_over_1t", "{:.1f}x"),
                         g("speedup_2t", "{:.2f}x"), round_trips(b)])
        markdown_table(out, "Side by side, step by step (BM_Paired_Step): medians of each iteration's ratio",
                       ["body", "N", "scatter 1t ms", "scatter 2t ms", "FCL Array ms", "Bullet ms",
                        "FCL Array / 1t", "Bullet / 1t", "1t / 2t", "round trip ns"], rows)
    for body in (0, 1):
        out.append(f"\n{BODIES[body]}: ms per step (ns per body), medians\n")
        out.append("| N | " + " | ".join(lbl for _, lbl, _ in METHODS) + " | FCL Array / scatter 1t | Bullet / scatter 1t | 1t / 2t | round trip ns, 1t / 2t runs |")
        out.append("|---" * (len(METHODS) + 5) + "|")
        for n in sorted(n for (b, n) in steps if b == body):
            row = steps[(body, n)]
            cells = []
            for key, _, _ in METHODS:
                if key in row:
                    t = ms(row[key])
                    cells.append(f"{t:.3g} ({1e6 * t / n:.0f})")
                else:
                    cells.append("-")
            def ratio(a, b):
                return f"{ms(row[a]) / ms(row[b]):.1f}x" if a in row and b in row else "-"
            out.append(f"| {n:,} | " + " | ".join(cells) + f" | {ratio('fcl_array', 'scatter/1')} | {ratio('bullet', 'scatter/1')} | {ratio('scatter/1', 'scatter/2')} | {round_trips(row.get('scatter/1', {}))} / {round_trips(row.get('scatter/2', {}))} |")
        out.append(f"\n{BODIES[body]}: contacts found and heap bytes per body (scatter: service only; peers: their world)\n")
        out.append("| N | scatter contacts | scatter heap B/body | service B/body | FCL Array heap B/body | Bullet contacts (manifolds) | Bullet heap B/body |")
        out.append("|---|---|---|---|---|---|---|")
        for n in sorted(n for (b, n) in steps if b == body):
            row = steps[(body, n)]
            s = row.get("scatter/1", {})
            f = row.get("fcl_array", {})
            bl = row.get("bullet", {})
            g = lambda r, k, fmt="{:.0f}": fmt.format(r[k]) if k in r else "-"
            out.append(f"| {n:,} | {g(s, 'contacts')} | {g(s, 'heap_per_body')} | {g(s, 'service_bytes_per_body')} | {g(f, 'heap_per_body')} | {g(bl, 'contacts')} | {g(bl, 'heap_per_body')} |")
    if overhead:
        rows = []
        for name, b in overhead:
            body = BODIES[int(re.search(r"body:(\d+)", name).group(1))]
            nb = int(re.search(r"neighbours_x100:(\d+)", name).group(1)) / 100
            rows.append([body, f"{nb:g}", f"{b['integrate_ms']:.2f}", f"{b['collide_ms']:.2f}",
                         f"{100 * b['collision_share']:.0f}%"])
        markdown_table(out, "Share of a host step (integrate every body, then collide), 72,200 bodies, 1 thread",
                       ["scene", "neighbours", "integrate ms", "collide ms", "collision share"], rows)
    return "\n".join(out)


def svg(steps):
    width, height, pad = 1040, 440, 80
    panel = (width - 3 * pad) / 2
    xs = [1e3, 1e6]
    per_body = [1e6 * ms(r) / n for (b, n), row in steps.items() for r in row.values()]
    y_lo = 10 ** math.floor(math.log10(max(min(per_body), 1e-3)))
    y_hi = 10 ** math.ceil(math.log10(max(per_body)))
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="12">',
             '<rect width="100%" height="100%" fill="white"/>']

    def x_of(i, n):
        return pad + i * (panel + pad) + panel * (math.log10(n) - 3) / 3

    def y_of(v):
        top, bottom = pad, height - pad
        return bottom - (bottom - top) * (math.log10(v) - math.log10(y_lo)) / (math.log10(y_hi) - math.log10(y_lo))

    for i, body in enumerate((0, 1)):
        x0 = pad + i * (panel + pad)
        parts.append(f'<text x="{x0 + panel / 2}" y="{pad - 25}" text-anchor="middle" font-size="14">{BODIES[body]}: time per body per step (wall, medians)</text>')
        parts.append(f'<rect x="{x0}" y="{pad}" width="{panel}" height="{height - 2 * pad}" fill="none" stroke="#444"/>')
        for e in range(3, 7):
            x = x_of(i, 10 ** e)
            parts.append(f'<line x1="{x}" y1="{pad}" x2="{x}" y2="{height - pad}" stroke="#ddd"/>')
            parts.append(f'<text x="{x}" y="{height - pad + 16}" text-anchor="middle">1e{e}</text>')
        e = math.log10(y_lo)
        while e <= math.log10(y_hi) + 1e-9:
            y = y_of(10 ** e)
            parts.append(f'<line x1="{x0}" y1="{y}" x2="{x0 + panel}" y2="{y}" stroke="#ddd"/>')
            label = f"{10 ** e:g} ns"
            parts.append(f'<text x="{x0 - 4}" y="{y + 4}" text-anchor="end">{label}</text>')
            e += 1
        parts.append(f'<text x="{x0 + panel / 2}" y="{height - pad + 34}" text-anchor="middle">bodies N</text>')
        for key, label, colour in METHODS:
            pts = sorted((n, 1e6 * ms(row[key]) / n) for (b, n), row in steps.items() if b == body and key in row)
            if not pts:
                continue
            path = " ".join(f"{x_of(i, n):.1f},{y_of(v):.1f}" for n, v in pts)
            parts.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-width="2"/>')
            for n, v in pts:
                parts.append(f'<circle cx="{x_of(i, n):.1f}" cy="{y_of(v):.1f}" r="3" fill="{colour}"/>')
        base = [(n, 1e6 * ms(row["scatter/1"]) / n) for (b, n), row in steps.items() if b == body and "scatter/1" in row]
        if base:
            n0, v0 = min(base)
            ref = [(n, v0 * math.log(n) / math.log(n0)) for n in (1e3, 1e4, 1e5, 1e6) if n >= n0]
            path = " ".join(f"{x_of(i, n):.1f},{y_of(v):.1f}" for n, v in ref)
            parts.append(f'<polyline points="{path}" fill="none" stroke="#888" stroke-dasharray="5,4"/>')
    ly = height - 10
    lx = 10
    for key, label, colour in METHODS + [("ref", "N log N growth from scatter 1 thread at 1e3", "#888")]:
        parts.append(f'<line x1="{lx}" y1="{ly - 4}" x2="{lx + 18}" y2="{ly - 4}" stroke="{colour}" stroke-width="2"' + (' stroke-dasharray="5,4"' if key == "ref" else "") + "/>")
        parts.append(f'<text x="{lx + 22}" y="{ly}">{label}</text>')
        lx += 22 + 6.8 * len(label) + 12
    parts.append("</svg>")
    return "\n".join(parts)


def main():
    context, steps, overhead, paired = load(sys.argv[1])
    print(f"# {context.get('date', '')}, {context.get('num_cpus', '?')} CPUs, load {context.get('load_avg', '')}")
    print(tables(steps, overhead, paired))
    if not steps:  # a filtered run without the BM_Step_* rows: keep the plot as it is
        print(f"\nno BM_Step_* rows: {sys.argv[2]} not written")
        return
    with open(sys.argv[2], "w") as f:
        f.write(svg(steps) + "\n")


if __name__ == "__main__":
    main()
