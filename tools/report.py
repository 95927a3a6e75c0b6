#!/usr/bin/python3
"""Render an rcal calibration report: DIR/report.json (written by `rcal fit --report DIR`)
becomes DIR/index.html plus PNG figures, viewable offline (no external resources).
A plan (`rcal plan --report DIR`, "kind": "plan") gets its own page: plan_workspace.png
(the planned tool points over the working volume, three projections) and
plan_curve.png (the predicted position error against the pose count).

Figures:
  errors_per_pose.png   position error of every pose before and after, by set
  histograms.png        error histograms before/after, calibration and control sets
  parameters.png        identified parameter errors with +-3 sigma bars
  workspace.png         measured tool points in three projections, coloured by error after;
                        with `fit --plan` also the planned poses (measured ones ringed,
                        missing ones crossed)
  plan_curve.png        with `fit --plan` of a plan made with --curve: the plan's predicted
                        error against the pose count, and what this fit reached
  solvers.png           solver comparison (only when several solvers ran)

usage: tools/report.py DIR
Uses Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import html
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SET_COLOURS = {"cal": "#1f77b4", "ctl": "#ff7f0e", "out": "#d62728"}
SET_NAMES = {"cal": "calibration", "ctl": "control", "out": "removed outliers"}
DPI = 110
STYLE = """<style>
body { font-family: sans-serif; margin: 2em; max-width: 1300px; color: #222; }
table { border-collapse: collapse; margin: 1em 0; }
th, td { border: 1px solid #bbb; padding: 3px 8px; text-align: right; }
th { background: #eee; } td:first-child, th:first-child { text-align: left; }
img { max-width: 100%; border: 1px solid #ddd; } .warn { color: #a40; }
</style>"""


def load(directory):
    path = os.path.join(directory, "report.json")
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def poses_by_set(rep):
    out = {}
    for p in rep["poses"]:
        out.setdefault(p["set"], []).append(p)
    return out


def fig_errors_per_pose(rep, directory):
    groups = poses_by_set(rep)
    fig, axes = plt.subplots(len(groups), 1, figsize=(10, 2.8 * len(groups)), squeeze=False)
    for ax, (name, poses) in zip(axes[:, 0], sorted(groups.items())):
        x = np.arange(len(poses))
        before = [p["before_mm"] for p in poses]
        after = [p["after_mm"] for p in poses]
        ax.bar(x, before, color="#cccccc", label="before", width=0.9)
        ax.bar(x, after, color=SET_COLOURS.get(name, "#2ca02c"), label="after", width=0.6)
        ax.set_ylabel("position error [mm]")
        ax.set_title(f"{SET_NAMES.get(name, name)} set: {len(poses)} poses")
        ax.set_xlim(-1, len(poses))
        if len(poses) <= 60:
            ax.set_xticks(x)
            ax.set_xticklabels([str(p["id"]) for p in poses], rotation=90, fontsize=7)
        else:
            ax.set_xlabel("pose (file order; ids in report.json)")
        ax.legend(loc="upper right")
        ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "errors_per_pose.png"), dpi=DPI)
    plt.close(fig)


def fig_histograms(rep, directory):
    groups = poses_by_set(rep)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for ax, key, title in ((axes[0], "before_mm", "before calibration"), (axes[1], "after_mm", "after calibration")):
        data = [np.array([p[key] for p in groups[s]]) for s in sorted(groups)]
        hi = max((d.max() for d in data if len(d)), default=1.0)
        bins = np.linspace(0.0, hi * 1.05 if hi > 0 else 1.0, 25)
        for s, d in zip(sorted(groups), data):
            ax.hist(d, bins=bins, alpha=0.6, color=SET_COLOURS.get(s, "#2ca02c"),
                    label=f"{SET_NAMES.get(s, s)} (mean {d.mean():.3f} mm)")
        ax.set_xlabel("position error [mm]")
        ax.set_ylabel("poses")
        ax.set_title(title)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "histograms.png"), dpi=DPI)
    plt.close(fig)


def fig_parameters(rep, directory):
    params = rep["parameters"]
    by_unit = {}
    for p in params:
        by_unit.setdefault(p["unit"], []).append(p)
    units = sorted(by_unit)
    if not units:
        return False
    heights = [max(2.0, 0.28 * len(by_unit[u]) + 1.0) for u in units]
    fig, axes = plt.subplots(len(units), 1, figsize=(9, sum(heights)), squeeze=False,
                             gridspec_kw={"height_ratios": heights})
    for ax, unit in zip(axes[:, 0], units):
        ps = by_unit[unit]
        y = np.arange(len(ps))[::-1]
        vals = np.array([p["value"] for p in ps])
        errs = 3.0 * np.array([p["std"] for p in ps])
        ax.errorbar(vals, y, xerr=errs, fmt="o", color="#1f77b4", ecolor="#7f7f7f", capsize=3)
        if "truth" in ps[0]:
            ax.plot([p["truth"] for p in ps], y, "x", color="#d62728", label="truth")
            ax.legend(fontsize=8)
        ax.axvline(0.0, color="black", lw=0.8)
        ax.set_yticks(y)
        ax.set_yticklabels([p["name"] for p in ps], fontsize=8)
        ax.set_xlabel(f"identified error [{unit}], bars = +-3 sigma")
        ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "parameters.png"), dpi=DPI)
    plt.close(fig)
    return True


def fig_workspace(rep, directory):
    poses = rep["poses"]
    xyz = np.array([p["xyz_mm"] for p in poses])
    err = np.array([p["after_mm"] for p in poses])
    marker = ["o" if p["set"] == "cal" else "^" for p in poses]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4), layout="constrained")
    vmax = max(err.max(), 1e-9)
    sc = None
    for ax, (i, j, name) in zip(axes, ((0, 1, "x-y"), (0, 2, "x-z"), (1, 2, "y-z"))):
        for m in ("o", "^"):
            sel = np.array([mk == m for mk in marker])
            if sel.any():
                sc = ax.scatter(xyz[sel, i], xyz[sel, j], c=err[sel], cmap="viridis", vmin=0.0, vmax=vmax,
                                marker=m, s=22, edgecolors="none")
        ax.set_xlabel("xyz"[i] + " [mm]")
        ax.set_ylabel("xyz"[j] + " [mm]")
        ax.set_title(f"{name} projection")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    plan = rep.get("plan")
    if plan and plan.get("poses"):
        xyz_p = np.array([p["xyz_mm"] for p in plan["poses"]])
        got = np.array([p["measured_as"] is not None for p in plan["poses"]])
        for ax, (i, j) in zip(axes, ((0, 1), (0, 2), (1, 2))):
            if got.any():
                ax.scatter(xyz_p[got, i], xyz_p[got, j], s=70, facecolors="none", edgecolors="#d62728",
                           linewidths=0.9, label="planned, measured")
            if (~got).any():
                ax.scatter(xyz_p[~got, i], xyz_p[~got, j], s=60, c="#d62728", marker="x", linewidths=1.4,
                           label="planned, missing")
        axes[0].legend(loc="best", fontsize=8)
    fig.colorbar(sc, ax=axes, label="position error after [mm]  (o calibration, ^ control)")
    fig.savefig(os.path.join(directory, "workspace.png"), dpi=DPI, bbox_inches="tight")
    plt.close(fig)


def fig_solvers(rep, directory):
    runs = rep.get("runs", [])
    if len(runs) < 2:
        return False
    sets = [s for s in ("calibration", "control", "complete") if runs[0]["after"].get(s)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    width = 0.8 / len(runs)
    x = np.arange(len(sets))
    for k, run in enumerate(runs):
        means = [run["after"][s]["position_mm"]["mean"] for s in sets]
        maxes = [run["after"][s]["position_mm"]["max"] for s in sets]
        axes[0].bar(x + k * width, means, width, label=f"{run['solver']} ({run['seconds'] * 1e3:.1f} ms)")
        axes[1].bar(x + k * width, maxes, width, label=run["solver"])
    for ax, what in zip(axes, ("mean", "max")):
        ax.set_xticks(x + width * (len(runs) - 1) / 2)
        ax.set_xticklabels(sets)
        ax.set_ylabel(f"{what} position error after [mm]")
        ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "solvers.png"), dpi=DPI)
    plt.close(fig)
    return True


def fig_selection(rep, directory):
    """The forward selection's curve: mean position error against the parameter count."""
    sel = rep.get("selection")
    if not sel or not sel.get("curve"):
        return False
    curve = sel["curve"]
    k = [c["parameters"] for c in curve]
    fig, ax = plt.subplots(figsize=(7, 4.2), layout="constrained")
    ax.plot(k, [c["calibration_mm"] for c in curve], "o-", label="calibration poses (in-sample)")
    if sel["mode"] == "cv":
        ax.plot(k, [c["held_out_mm"] for c in curve], "s--", label=f"held out ({sel['folds']}-fold)")
    kept = [c["parameters"] for c in curve if c["accepted"]]
    ax.axvline(max(kept), color="#888", lw=0.8)
    for c in curve[1:]:
        ax.annotate(c["added"], (c["parameters"], c["calibration_mm"]), fontsize=7, rotation=45,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("parameters")
    ax.set_ylabel("mean position error [mm]")
    ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.savefig(os.path.join(directory, "selection.png"), dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return True


def selection_section(sel):
    """The forward selection's rule and curve as a table."""
    if not sel:
        return ""
    e = html.escape
    cv = sel["mode"] == "cv"
    rule = (f"held-out mean position error, {sel['folds']}-fold cross-validation (seed {sel['seed']}); stop when "
            "it does not fall by more than its standard error") if cv else (
            f"mean position error over the calibration poses; stop when the best next parameter gains under "
            f"{sel['min_gain'] * 100:g}%")

    def mm(v):
        return "" if v is None else f"{v:.4f}"

    def change(g):
        return "" if g is None else f"{-100 * g:+.1f}%"

    rows = "".join(
        f"<tr><td>{c['parameters']}</td><td>{e(c['added'] or '(start)')}</td><td>{mm(c['calibration_mm'])}</td>"
        + (f"<td>{mm(c['held_out_mm'])}</td>" if cv else "")
        + f"<td>{change(c['gain'])}</td><td>{'kept' if c['accepted'] else 'not kept'}</td></tr>"
        for c in sel["curve"])
    head = "<tr><th>parameters</th><th>added</th><th>calibration [mm]</th>" + (
        "<th>held out [mm]</th>" if cv else "") + "<th>change</th><th></th></tr>"
    return (f"<h2>Forward selection (Sec. 11.3)</h2><p>{e(rule)}; {e(sel['stop'])}.</p>"
            f"<table>{head}{rows}</table>")


def stats_rows(block):
    cells = []
    for s in ("calibration", "control", "complete"):
        b = block.get(s)
        if not b:
            cells.append("<td colspan=4>-</td>")
            continue
        p = b["position_mm"]
        cells.append(f"<td>{b['poses']}</td><td>{p['mean']:.3f}</td><td>{p['std']:.3f}</td><td>{p['max']:.3f}</td>")
    return "".join(cells)


def outliers_section(o, removed):
    """The outlier rule ("outlier_test") and the removed poses ("outliers")."""
    if not o or o["mode"] == "off":
        return ""
    e = html.escape
    if o["mode"] == "auto" and not o["tested"]:
        return f"<h2>Outliers</h2><p>not tested: {e(o['skipped'] or '')}</p>"
    if o["mode"] == "auto":
        rule = (f"robust fit (IRLS, Huber then Cauchy), robust scale {o['scale']:.3g}; a pose whose standardised "
                f"residual with its leverage exceeds {o['threshold']:.3g} (chi-square, 1 - {o['alpha']:g}) is "
                f"removed, at most {o['max_share'] * 100:g}% of the {o['tested_poses']} calibration poses")
    else:
        rule = "the poses named by --outliers"

    def number(v):
        return "" if v is None else f"{v:.4g}"

    rows = "".join(
        f"<tr><td>{e(str(r['id']))}</td><td>{r['line']}</td><td>{r['position_mm']:.3f}</td>"
        f"<td>{number(r['standardised'])}</td></tr>" for r in removed)
    table = ("<table><tr><th>id</th><th>line</th><th>residual [mm]</th><th>standardised</th></tr>" + rows +
             "</table>") if removed else "<p>none removed</p>"
    return f"<h2>Outliers</h2><p>{e(rule)}.</p>{table}"


def page(rep, figures):
    e = html.escape
    primary = rep["runs"][rep.get("primary", 0)]
    rows = [f"<tr><th>before</th><td>nominal</td>{stats_rows(primary['before'])}</tr>"]
    for run in rep["runs"]:
        rows.append(f"<tr><th>after</th><td>{e(run['solver'])} ({run['seconds'] * 1e3:.1f} ms, "
                    f"{run['iterations']} it.)</td>{stats_rows(run['after'])}</tr>")
    params = "".join(
        f"<tr><td>{e(p['name'])}</td><td>{e(p['kind'])}</td><td>{p['value']:.6g}</td>"
        f"<td>{p['std']:.3g}</td><td>{e(p['unit'])}</td></tr>" for p in rep["parameters"])
    warnings = "".join(f"<li>{e(w)}</li>" for w in rep.get("warnings", []))
    predicted = "".join(
        f"<li>{e(run['solver'])}: {run['predicted']['position_mm']['mean']:.4f} mm mean (p95 "
        f"{run['predicted']['position_mm']['p95']:.4f} mm; the parameters' uncertainty alone "
        f"{run['predicted']['parameters_mm']['mean']:.4f} mm), measured "
        f"{run['after']['control']['position_mm']['mean']:.4f} mm</li>"
        for run in rep["runs"] if run.get("predicted") and run["after"].get("control"))
    if predicted:
        predicted = ("<p>Position error predicted at the control poses (the parameter covariance propagated, "
                     "with the measurement's noise at the residuals' scale):</p><ul>" + predicted + "</ul>")
    outliers = outliers_section(rep.get("outlier_test"), rep.get("outliers", []))
    plan = plan_section(rep.get("plan"))
    selection = selection_section(rep.get("selection"))
    imgs = "".join(f'<h2>{e(title)}</h2><img src="{name}" alt="{e(title)}">' for name, title in figures)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>rcal report: {e(rep['robot'])}</title>
{STYLE}</head><body>
<h1>Calibration report: {e(rep['robot'])}</h1>
<p>approach <b>{e(rep['approach'])}</b>, mode <b>{e(rep['mode'])}</b>, G = {rep['G']},
{len(rep['parameters'])} parameters, {len(rep['poses'])} poses. Positions in mm.</p>
{'<ul class="warn">' + warnings + '</ul>' if warnings else ''}
<table><tr><th></th><th></th><th colspan=4>calibration set</th><th colspan=4>control set</th>
<th colspan=4>complete set</th></tr>
<tr><th></th><th>model</th>{'<th>poses</th><th>average</th><th>s.dev.</th><th>max</th>' * 3}</tr>
{''.join(rows)}</table>
{predicted}
{plan}
{outliers}
{selection}
{imgs}
<h2>Parameters</h2>
<table><tr><th>name</th><th>kind</th><th>value</th><th>std</th><th>unit</th></tr>{params}</table>
<p>Written by rcal. Figures: matplotlib {matplotlib.__version__}.</p>
</body></html>
"""


def plan_section(plan):
    """`rcal fit --plan`: the planned poses measured and missing, the plan's prediction beside the fit's."""
    if not plan:
        return ""
    e = html.escape
    text = (f"<h2>Plan</h2><p>{e(plan['file'])}: {plan['planned']} planned poses, {plan['measured']} measured, "
            f"{plan['calibrating']} of them in the calibration set; {plan['unplanned']} data poses at no planned "
            f"pose.")
    if plan["missing"]:
        text += " Missing: " + ", ".join(e(str(m)) for m in plan["missing"]) + "."
    if plan.get("made_for"):
        text += f" Planned for {e(plan['made_for'])}."
    names = (("planned", "plan: predicted, the parameters' share (its working volume)"),
             ("fit_parameters", "fit: predicted, the parameters' share (control poses)"),
             ("fit_total", "fit: predicted, with the measurement noise (control poses)"),
             ("measured", "fit: measured control error"))
    rows = ""
    for key, label in names:
        v = plan["position_mm"].get(key)
        cells = f"<td>{v['mean']:.4f}</td><td>{v['p95']:.4f}</td>" if v else "<td>-</td><td>-</td>"
        rows += f"<tr><td>{e(label)}</td>{cells}</tr>"
    table = ("<table><tr><th>position error after calibration [mm]</th><th>mean</th><th>p95</th></tr>" + rows +
             "</table>")
    poses = "".join(f"<tr><td>{e(str(p['id']))}</td><td>{e(str(p['measured_as'])) if p['measured_as'] else 'missing'}"
                    f"</td><td>{e(str(p['set'] or ''))}</td></tr>" for p in plan["poses"])
    return (text + "</p>" + table + "<table><tr><th>planned pose</th><th>measured as</th><th>set</th></tr>" + poses +
            "</table>")


def fig_fit_plan_curve(rep, directory):
    """`fit --plan`: the plan's curve, its prediction for the poses planned, and this fit."""
    plan = rep.get("plan")
    if not plan or not plan.get("curve"):
        return False
    pos = plan["position_mm"]
    fig, ax = curve_figure(plan["curve"], "plan: predicted ")
    if pos.get("planned"):
        ax.plot([plan["planned"]], [pos["planned"]["mean"]], "D", color="#2ca02c", label="plan: the poses planned")
    if pos.get("fit_parameters"):
        ax.plot([plan["calibrating"]], [pos["fit_parameters"]["mean"]], "^", color="#9467bd", ms=8,
                label="fit: predicted (parameters' share)")
    if pos.get("measured"):
        ax.plot([plan["calibrating"]], [pos["measured"]["mean"]], "*", color="#d62728", ms=12,
                label="fit: measured control error")
    ax.set_xlabel("poses (the fit's: planned poses in the calibration set)")
    ax.set_ylabel("position error after calibration [mm]")
    ax.legend(fontsize=8)
    fig.savefig(os.path.join(directory, "plan_curve.png"), dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return True


def curve_figure(curve, prefix):
    """A plan's predicted error against the pose count, mean and 95th percentile."""
    k = [c["poses"] for c in curve]
    fig, ax = plt.subplots(figsize=(7, 4.2), layout="constrained")
    ax.plot(k, [c["position_mm"]["mean"] for c in curve], "o-", label=prefix + "mean")
    ax.plot(k, [c["position_mm"]["p95"] for c in curve], "s--", label=prefix + "95th percentile")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    return fig, ax


def fig_plan_workspace(rep, directory):
    planned = np.array([p["xyz_mm"] for p in rep["poses"]])
    working = np.array(rep.get("working_xyz_mm", []) or np.zeros((0, 3)))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4), layout="constrained")
    for ax, (i, j, name) in zip(axes, ((0, 1, "x-y"), (0, 2, "x-z"), (1, 2, "y-z"))):
        if len(working):
            ax.scatter(working[:, i], working[:, j], c="#bbbbbb", s=6, edgecolors="none", label="working volume")
        ax.plot(planned[:, i], planned[:, j], "-", color="#1f77b4", alpha=0.35, lw=0.8)
        ax.scatter(planned[:, i], planned[:, j], c="#d62728", s=26, edgecolors="none", label="planned poses")
        ax.set_xlabel("xyz"[i] + " [mm]")
        ax.set_ylabel("xyz"[j] + " [mm]")
        ax.set_title(f"{name} projection")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    fig.savefig(os.path.join(directory, "plan_workspace.png"), dpi=DPI, bbox_inches="tight")
    plt.close(fig)


def fig_plan_curve(rep, directory):
    curve = rep["plan"].get("curve", [])
    if not curve:
        return False
    fig, ax = curve_figure(curve, "")
    ax.axvline(rep["plan"]["poses"], color="#888", lw=0.8)
    ax.set_xlabel("planned poses")
    ax.set_ylabel("predicted position error after calibration [mm]")
    ax.legend()
    fig.savefig(os.path.join(directory, "plan_curve.png"), dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return True


def plan_page(rep, figures):
    e = html.escape
    plan = rep["plan"]
    params = "".join(f"<tr><td>{e(p['name'])}</td><td>{p['std']:.3g}</td><td>{e(p['unit'])}</td></tr>"
                     for p in plan["parameters"])
    pred = plan.get("predicted")
    pred_text = (f"predicted position error after calibration over the working volume: mean "
                 f"{pred['position_mm']['mean']:.4f} mm, 95th percentile {pred['position_mm']['p95']:.4f} mm"
                 if pred else "")
    imgs = "".join(f'<h2>{e(title)}</h2><img src="{name}" alt="{e(title)}">' for name, title in figures)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>rcal plan: {e(rep['robot'])}</title>
{STYLE}</head><body>
<h1>Measurement plan: {e(rep['robot'])}</h1>
<p>{plan['poses']} poses, {e(plan['criterion'])}-optimal, from {plan['candidates']} candidates;
log det {plan['log_det']:.6g}, condition number {plan['condition']:.4g}, O1 {plan['o1']:.4g}.
{e(pred_text)}</p>
{imgs}
<h2>Predicted parameter std</h2>
<table><tr><th>name</th><th>std</th><th>unit</th></tr>{params}</table>
<p>Written by rcal. Figures: matplotlib {matplotlib.__version__}.</p>
</body></html>
"""


def write_page(directory, text):
    tmp = os.path.join(directory, "index.html.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, os.path.join(directory, "index.html"))


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    directory = sys.argv[1]
    rep = load(directory)
    figures = []
    if rep.get("kind") == "plan":
        fig_plan_workspace(rep, directory)
        figures.append(("plan_workspace.png", "Planned poses in the workspace"))
        if fig_plan_curve(rep, directory):
            figures.append(("plan_curve.png", "Predicted error against the pose count"))
        write_page(directory, plan_page(rep, figures))
        return 0
    fig_errors_per_pose(rep, directory)
    figures.append(("errors_per_pose.png", "Position error per pose"))
    fig_histograms(rep, directory)
    figures.append(("histograms.png", "Error histograms"))
    if fig_parameters(rep, directory):
        figures.append(("parameters.png", "Parameter estimates (+-3 sigma)"))
    fig_workspace(rep, directory)
    title = "Residual over the workspace" + (" and the planned poses" if rep.get("plan") else "")
    figures.append(("workspace.png", title))
    if fig_fit_plan_curve(rep, directory):
        figures.append(("plan_curve.png", "The plan's predicted error against the pose count, and this fit"))
    if fig_solvers(rep, directory):
        figures.append(("solvers.png", "Solver comparison"))
    if fig_selection(rep, directory):
        figures.append(("selection.png", "Forward selection: mean position error against the parameter count"))
    write_page(directory, page(rep, figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
