"""The comfort / road-holding trade-off report of a design study: one HTML file.

Reads a study's results (Parquet) and its study file's `[report]` table::

    [report]
    title = "Quarter car, ISO 8608 class B road at 20 m/s"
    comfort = "plant.body.aw"                   # x axis: a metric column (lower = more comfort)
    road_holding = ["plant.front.f_tyre_rms"]   # y axis: one metric, or the mean of several
    travel = "rms(plant.front.deflection)"      # second figure's y axis (optional)
    passive = "passive"                         # the series drawn as the passive curve

Each design point is the mean over its road seeds (failed runs are left out and counted).
The Pareto front (no other point better in both comfort and the other axis) is marked in
each figure. The figures are PNGs inlined as data: URIs, so the file opens offline.
"""

from __future__ import annotations

import base64
import html
import io
import json
import pathlib
import tomllib

import numpy as np


def _as_list(x):
    return [x] if isinstance(x, str) else list(x or [])


def _points(table, report):
    """Per series: list of (design point dict, comfort, road holding, travel, seeds ok)."""
    rows = table.to_pylist()
    comfort = report["comfort"]
    holding = _as_list(report["road_holding"])
    travel = _as_list(report.get("travel"))
    series = {}
    failed = {}
    for r in rows:
        if r["status"] != "ok":
            failed[r["series"]] = failed.get(r["series"], 0) + 1
            continue
        series.setdefault(r["series"], {}).setdefault(r["design"], []).append(r)
    out = {}
    for name, groups in series.items():
        pts = []
        for point, rs in groups.items():
            x = float(np.mean([r[comfort] for r in rs]))
            y = float(np.mean([np.mean([r[h] for h in holding]) for r in rs]))
            z = float(np.mean([np.mean([r[t] for t in travel]) for r in rs])) if travel else None
            pts.append((json.loads(point), x, y, z, len(rs)))
        # In the order of the design (soft -> hard along a swept damping, low -> high gain).
        pts.sort(key=lambda p: tuple(v if isinstance(v, (int, float)) else str(v) for v in p[0].values()))
        out[name] = pts
    return out, failed


def _axis_label(what, columns):
    return f"{what}: {columns[0]}" if len(columns) == 1 else f"{what}: mean of {len(columns)} (see table)"


def pareto(xs, ys):
    """Indices of the points no other point beats in both x and y (both minimised)."""
    order = np.lexsort((ys, xs))
    front, best = [], np.inf
    for i in order:
        if ys[i] < best:
            front.append(int(i))
            best = ys[i]
    return front


def _figure(points, passive, x_label, y_label, which, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    all_x, all_y, labels = [], [], []
    markers = "os^vDP*Xph"
    for k, (name, pts) in enumerate(points.items()):
        xs = [p[1] for p in pts]
        ys = [p[2] if which == "holding" else p[3] for p in pts]
        if name == passive:
            ax.plot(xs, ys, "k-", lw=1.6, marker="o", ms=4, label=f"{name} (soft -> hard)", zorder=3)
            ax.annotate("soft", (xs[0], ys[0]), fontsize=8, xytext=(5, 2), textcoords="offset points")
            ax.annotate("hard", (xs[-1], ys[-1]), fontsize=8, xytext=(5, 2), textcoords="offset points")
        else:
            ax.plot(xs, ys, ls=":", lw=0.8, marker=markers[k % len(markers)], ms=5, label=f"{name} (low -> high gain)", color=f"C{k}")
            ax.annotate("low", (xs[0], ys[0]), fontsize=6, color=f"C{k}", xytext=(3, -8), textcoords="offset points")
        all_x += xs
        all_y += ys
        labels += [name] * len(xs)
    front = pareto(np.array(all_x), np.array(all_y))
    fx = [all_x[i] for i in front]
    fy = [all_y[i] for i in front]
    ax.plot(fx, fy, color="crimson", lw=2.5, alpha=0.35, zorder=1, label="Pareto front (all points)")
    ax.scatter(fx, fy, s=110, facecolors="none", edgecolors="crimson", lw=1.2, zorder=4)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.set_title(title, fontsize=10)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode(), [labels[i] for i in front]


def write_report(study_path, results_path, out_dir):
    """Write `<out_dir>/<study name>.html`; returns its path."""
    import pyarrow.parquet as pq

    doc = tomllib.loads(pathlib.Path(study_path).read_text())
    name = doc.get("name", pathlib.Path(study_path).stem)
    report = doc.get("report")
    if not report or "comfort" not in report or "road_holding" not in report:
        raise ValueError(f"{study_path}: a [report] table with `comfort` and `road_holding` is needed")
    table = pq.read_table(results_path)
    points, failed = _points(table, report)
    passive = report.get("passive", "passive")
    holding = _as_list(report["road_holding"])
    travel = _as_list(report.get("travel"))
    title = report.get("title", name)
    x_label = f"comfort: {report['comfort']}"
    figures = []
    png, front = _figure(points, passive, x_label, _axis_label("road holding", holding), "holding",
                         f"{title}: comfort vs road holding")
    figures.append(("Comfort vs road holding (RMS dynamic tyre force)", png, front))
    if travel:
        png, front_t = _figure(points, passive, x_label, _axis_label("suspension travel", travel), "travel",
                               f"{title}: comfort vs suspension travel")
        figures.append(("Comfort vs suspension travel", png, front_t))

    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{html.escape(name)}</title>",
        "<style>body{font-family:sans-serif;max-width:1000px;margin:1em auto}table{border-collapse:collapse;font-size:12px}"
        "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}th{background:#eee}img{max-width:100%}</style>",
        "</head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f"<p>Study <code>{html.escape(name)}</code>: {table.num_rows} runs, {sum(failed.values())} failed"
        + (" (" + ", ".join(f"{html.escape(k)} {v}" for k, v in failed.items()) + ")" if failed else "")
        + f". Axes: comfort = <code>{html.escape(report['comfort'])}</code>; road holding = mean of "
        f"<code>{html.escape(', '.join(holding))}</code>"
        + (f"; travel = mean of <code>{html.escape(', '.join(travel))}</code>" if travel else "") + ". "
        "Each point is the mean over its road seeds. Lower is better on every axis; circled points form the "
        "Pareto front of all points in that plane.</p>",
    ]
    for caption, png, front in figures:
        counts = {s: front.count(s) for s in dict.fromkeys(front)}
        parts.append(f"<figure><img class='figure' alt='{html.escape(caption)}' src='data:image/png;base64,{png}'>"
                     f"<figcaption>{html.escape(caption)}. Pareto front: "
                     + ", ".join(f"{html.escape(s)} ({n})" for s, n in counts.items()) + "</figcaption></figure>")
    parts.append("<h2>Points</h2><table><tr><th>series</th><th>design point</th><th>comfort</th><th>road holding</th>"
                 + ("<th>travel</th>" if travel else "") + "<th>seeds</th></tr>")
    for s, pts in points.items():
        for point, x, y, z, n in pts:
            label = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}" for k, v in point.items())
            parts.append(f"<tr><td style='text-align:left'>{html.escape(s)}</td><td style='text-align:left'>{html.escape(label)}</td>"
                         f"<td>{x:.4g}</td><td>{y:.4g}</td>" + (f"<td>{z:.4g}</td>" if travel else "") + f"<td>{n}</td></tr>")
    parts.append("</table>")
    bad = [r for r in table.to_pylist() if r["status"] != "ok"]
    if bad:
        parts.append("<h2>Failed runs</h2><table><tr><th>series</th><th>key</th><th>error</th></tr>")
        for r in bad:
            parts.append(f"<tr><td>{html.escape(r['series'])}</td><td>{r['key'][:12]}</td>"
                         f"<td style='text-align:left'><pre>{html.escape(r['error'])}</pre></td></tr>")
        parts.append("</table>")
    parts.append("</body></html>")
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.html"
    path.write_text("\n".join(parts))
    return path
