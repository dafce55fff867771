"""`rods bench`: the user path, the work-precision sweeps, stability, sweeps and the symbolic costs, written to a folder."""
import csv
import io
import json
import os
import platform
import time
from importlib import metadata
from pathlib import Path

from simulate.output.files import write_atomic

from . import costs
from . import stability as stability_bench
from . import sweep as sweep_bench
from .figure import user_path_png, work_precision_png
from .user_path import estimate_factors, startup, user_path, worst_ratio
from .work_precision import as_rows, cases, headline, sweep, table, unvouched

GOAL = 100.0  # DOP853 / rods.compute on every length of the user path (tolerance 1e-10)
OVER_FIXED = 2.0  # rods.compute / the best fixed mesh, at most
BUDGET = {True: 5.0, False: 30.0}  # seconds one run may take before tighter settings are skipped
PACKAGES = ("numpy", "scipy", "mpmath", "sympy", "matplotlib")


def machine():
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {"cores": os.cpu_count(), "platform": platform.platform(), "processor": platform.machine(),
            "python": platform.python_version(), "packages": versions}


def _csv(records):
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(["scene", "method", "setting", "error", "seconds", "evaluations", "runs"])
    writer.writerows(as_rows(records))
    return text.getvalue()


def _user_path_table(rows):
    cell = lambda v, f: "-" if v is None else format(v, f)
    lines = ["| L | tolerance | rods.compute (s) | first call (s) | error | estimate | best fixed mesh (s) | its panels | "
             "its x(L) alone (s) | ours / fixed | DOP853 (s) | DOP853 rtol | DOP853 error | ratio | nested quad (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['length']:g} | {r['tolerance']:g} | {r['ours_seconds']:.3g} | {r['ours_first_call_seconds']:.3g} | "
                     f"{r['ours_error']:.2g} | {r['ours_estimate']:.2g} | {cell(r['fixed_seconds'], '.3g')} | "
                     f"{cell(r['fixed_panels'], 'd')} | {cell(r['fixed_end_point_seconds'], '.3g')} | "
                     f"{cell(r['adaptive_over_fixed'], '.2f')} | {r['dop853_seconds']:.3g} | "
                     f"{r['dop853_rtol']:.2g} | {r['dop853_error']:.2g}{'' if r['dop853_met'] else '*'} | {r['ratio']:.0f} | "
                     f"{cell(r['quad_seconds'], '.3g')} |")
    return lines


def _markdown(records, summary):
    top = summary["headline"]
    ratio = f"{top['ratio']:.0f}x" if top["ratio"] is not None else "not measured"
    info = summary["machine"]
    versions = ", ".join(f"{k} {v}" for k, v in info["packages"].items() if v)
    lines = [
        f"# Benchmark results ({'quick' if summary['quick'] else 'full'} run)", "",
        f"Machine: {info['cores']} cores, {info['processor']}, {info['platform']}; Python {info['python']}; {versions}.", "",
        "## The user path", "",
        "`rods.compute(scene, want=['centerline'])` (the whole path a user runs, again on the same scene; the first "
        "call, which also decides the mesh and measures its error, apart) beside the best fixed mesh (the fewest equal "
        "panels whose true error is within our estimate, same samples) and DOP853 with a hand-written scalar "
        "right-hand side built once, asked for the same samples, at the loosest rtol whose samples meet the "
        "tolerance (marked * where no rtol down to 1e-13 does: its most accurate run); loop medians, the three taking turns, and each ratio the median over the rounds. "
        f"Goals: at least {summary['goal']:g}x DOP853 on every length (tolerance 1e-10): "
        f"{'met' if summary['goal_met'] else 'NOT met'}, the worst {summary['user_path_ratio'] or float('nan'):.0f}x; "
        f"at most {OVER_FIXED:g}x the best fixed mesh on every row: {'met' if summary['over_fixed_goal_met'] else 'NOT met'}, "
        f"the worst {summary['user_path_over_fixed'] or float('nan'):.2f}x.", "",
        "### Scaling in L (tolerance 1e-10)", "", *_user_path_table(summary["user_path"]), "",
        "### Scaling in tolerance (L = 130)", "", *_user_path_table(summary["user_path_tolerance"]), "",
        "Nested quad: x(L) alone (not the samples) by scipy.integrate.quad over theta(s), itself a quad, at the "
        "loosest decade of epsabs that meets the tolerance (L <= 1e3 only: its cost grows with the square of L).", "",
        f"Start-up, whole processes (medians): `rods scene` on a centerline-only fig2c {summary['startup']['rods_scene_seconds']:.3g} s, "
        f"the minimal SciPy script writing the same samples {summary['startup']['scipy_script_seconds']:.3g} s: "
        f"{summary['startup']['ratio']:.2f}x (goal: at most 1x, {'met' if summary['startup_goal_met'] else 'NOT met'}). A "
        "centerline-only scene never imports SymPy: the scene parser reads expressions into its own tree "
        "(simulate/scene/formula.py); SymPy comes in for derivatives of B.", "",
        "## Stability: the critical length of fig2b", "",
        f"Goal: 1e-10 relative in at most {summary['stability']['goal']['goal_seconds'] * 1e3:g} ms through rods.compute "
        f"({'met' if summary['stability']['goal']['goal_met'] else 'NOT met'}); reference {summary['stability']['reference']!r} "
        "(the same search on a four times finer first mesh).", "",
        "| method | setting | critical length | error | estimate | seconds |", "|---|---|---|---|---|---|",
        *[f"| {r['method']} | {r['setting']:g} | {r['critical_length']!r} | {r['error']:.2g} | "
          f"{'-' if r['estimate'] is None else format(r['estimate'], '.2g')} | {r['seconds']:.3g} |" for r in summary["stability"]["rows"]],
        "",
        "## rods sweep", "",
        f"{summary['sweep']['points']:.0f} points of Greenhill's scene (stability): direct loop "
        f"{summary['sweep']['direct_seconds']:.3g} s, `run_sweep` in process {summary['sweep']['in_process_seconds']:.3g} s "
        f"(overhead {summary['sweep']['overhead_ms_per_point']:.2f} ms per point, goal {summary['sweep']['goal_ms']:g} ms: "
        f"{'met' if summary['sweep']['goal_met'] else 'NOT met'}), two worker processes "
        f"{summary['sweep']['two_workers_seconds']:.3g} s (speed-up {summary['sweep']['speedup_two_workers']:.2f}x, "
        "pool start-up included).", "",
        "## The best case", "",
        f"Headline (the worse of {', '.join(r['scene'] for r in summary['headline_by_scene'])}): "
        f"DOP853 (hand-written scalar right-hand side) to an end-point error of 1e-10 takes {ratio} the time the "
        f"fixed-mesh spectral quadrature, its panel count picked against the reference, takes to 1e-12 on {top['scene']}."
        + (f" With the generated kernels in DOP853's right-hand side the worse ratio is {summary['headline_kernel_rhs']['ratio']:.0f}x."
           if summary["headline_kernel_rhs"]["ratio"] is not None else ""), "",
        "| scene | ours to 1e-12 (s) | DOP853 to 1e-10 (s) | DOP853 rtol | ratio |", "|---|---|---|---|---|",
    ]
    for row in summary["headline_by_scene"]:
        cell = lambda v, f: f.format(v) if v is not None else "-"
        lines.append(f"| {row['scene']} | {cell(row['ours_seconds'], '{:.3g}')} | {cell(row['dop853_seconds'], '{:.3g}')} | "
                     f"{cell(row['dop853_rtol'], '{:g}')} | {cell(row['ratio'], '{:.0f}')} |")
    lines += ["", "## Symbolic phases (fresh interpreter)", "", "| phase | seconds |", "|---|---|"]
    lines += [f"| {k} | {v:.2f} |" for k, v in summary["phases"].items()]
    lines += ["", "## Kernel throughput", "", "| kernel | implementation | points | points/s |", "|---|---|---|---|"]
    lines += [f"| {r['kernel']} | {r['implementation']} | {r['points']} | {r['points_per_second']:.3g} |" for r in summary["throughput"]]
    lines += ["", "## References", ""]
    lines += [f"- {name}: {ref['method']}; estimated error {ref['error']:.2g}" for name, ref in summary["references"].items()]
    if summary["notes"] or summary["warnings"]:
        lines += ["", "## Notes", ""] + [f"- {n}" for n in summary["warnings"] + summary["notes"]]
    lines += ["", "## Work-precision table", "", "error = max over components of |x(L) - x_ref(L)|; seconds = median "
              "wall time of `runs` runs after a warm-up; evaluations = integrand (right-hand side) calls or points.", "",
              "| scene | method | setting | error | seconds | evaluations | runs |", "|---|---|---|---|---|---|---|"]
    lines += ["| " + " | ".join(row) + " |" for row in as_rows(records)]
    return "\n".join(lines) + "\n"


def bench(out, quick=False, strict=False, log=print):
    """Run everything, write DIR/{work_precision.csv, work_precision.png, summary.json, RESULTS.md}; exit status."""
    started = time.perf_counter()
    out = Path(out)
    records, references, notes = [], {}, []
    log(f"work-precision ({'quick' if quick else 'full'}):")
    for case in cases(quick):
        found, exact, skipped = sweep(case, BUDGET[quick], log=log)
        records += found
        notes += skipped
        references[case.name] = {"method": exact.method, "digits": exact.digits, "error": exact.error,
                                  "closed_form_vs_quadrature": exact.check}
    worse, by_scene = headline(records)
    kernel_rhs = headline(records, baseline="DOP853")[0]
    log("user path (rods.compute against the best fixed mesh and DOP853, the same samples):")
    path_rows, tolerance_rows = user_path(quick, log=log)
    every_row = path_rows + tolerance_rows
    log("start-up (whole processes, centerline-only fig2c):")
    start_up = startup(repeats=3 if quick else 5)
    log(f"  rods scene {start_up['rods_scene_seconds']:.3g} s, the minimal SciPy script {start_up['scipy_script_seconds']:.3g} s: "
        f"{start_up['ratio']:.2f}x (samples agree to {start_up['samples_agree_to']:.2g})")
    log("critical length of fig2b (rods.compute against DOP853 shooting):")
    reference, stability_rows = stability_bench.rows(quick)
    stability_rows = [{k: (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v) for k, v in r.items()}
                      for r in stability_rows]
    stability_goal = {k: (bool(v) if k == "goal_met" else float(v) if v is not None else None)
                      for k, v in stability_bench.goal(stability_rows).items()}
    for r in stability_rows:
        log(f"  {r['method']} {r['setting']:g}: {r['critical_length']!r} (error {r['error']:.2g}) in {r['seconds'] * 1e3:.3g} ms")
    log("rods sweep (overhead per point, two workers):")
    sweep_costs = {k: (bool(v) if isinstance(v, bool) else float(v)) for k, v in sweep_bench.measure(quick).items()}
    log(f"  {sweep_costs['points']:.0f} points: direct {sweep_costs['direct_seconds']:.3g} s, in process "
        f"{sweep_costs['in_process_seconds']:.3g} s, two workers {sweep_costs['two_workers_seconds']:.3g} s")
    log("symbolic phases and kernel throughput:")
    phases = costs.phase_seconds()
    rates = costs.throughput(points=10 ** 5 if quick else 10 ** 6, mp_points=10 ** 3 if quick else 10 ** 5)
    warnings = [f"{r.scene} spectral-adaptive asked for {r.setting:g} returned an error of {r.error:.3g}"
                for r in unvouched(records)]
    warnings += [f"reference for {name} is only good to {ref['error']:.2g}" for name, ref in references.items()
                 if ref["error"] > 1e-30]
    if worse["ratio"] is None:
        warnings.append(f"headline not measured on {worse['scene']}: no run of one of the two methods reached its error")
    over_fixed = [r["adaptive_over_fixed"] for r in every_row if r["adaptive_over_fixed"] is not None]
    summary = {"user_path": path_rows, "user_path_tolerance": tolerance_rows, "user_path_ratio": worst_ratio(path_rows),
               "user_path_estimate_factors": estimate_factors(every_row),
               "user_path_over_fixed": max(over_fixed) if over_fixed else None,
               "stability": {"scene": "fig2b", "reference": float(reference), "rows": stability_rows, "goal": stability_goal},
               "sweep": sweep_costs, "startup": start_up,
               "headline": worse, "headline_by_scene": by_scene, "headline_kernel_rhs": kernel_rhs, "goal": GOAL,
               "goal_met": worst_ratio(path_rows) is not None and worst_ratio(path_rows) >= GOAL, "quick": quick,
               "over_fixed_goal_met": bool(over_fixed) and max(over_fixed) <= OVER_FIXED,
               "startup_goal_met": start_up["ratio"] <= 1.0,
               "phases": phases, "throughput": rates, "references": references, "machine": machine(),
               "warnings": warnings, "notes": notes, "seconds": round(time.perf_counter() - started, 3)}
    write_atomic(out / "work_precision.csv", _csv(records))
    write_atomic(out / "work_precision.png", work_precision_png(records))
    if path_rows:
        write_atomic(out / "user_path.png", user_path_png(path_rows, tolerance_rows))
    write_atomic(out / "RESULTS.md", _markdown(records, summary))
    write_atomic(out / "summary.json", json.dumps(summary, indent=2) + "\n")

    log(table(records))
    log("")
    for row in by_scene:
        ratio = f"{row['ratio']:.0f}x" if row["ratio"] is not None else "not measured"
        log(f"headline {row['scene']}: DOP853 to 1e-10 {row['dop853_seconds']} s / spectral to 1e-12 "
            f"{row['ours_seconds']} s = {ratio}")
    if kernel_rhs["ratio"] is not None:
        log(f"with the generated kernels in DOP853's right-hand side instead: {kernel_rhs['ratio']:.0f}x on {kernel_rhs['scene']}")
    path_ratio = summary["user_path_ratio"]
    log(f"user path (what rods.compute does): at least {path_ratio:.0f}x DOP853 with the same samples over L, goal {GOAL:g}x "
        f"{'met' if summary['goal_met'] else 'NOT met'}; at most {summary['user_path_over_fixed'] or float('nan'):.2f}x the "
        f"best fixed mesh, goal {OVER_FIXED:g}x {'met' if summary['over_fixed_goal_met'] else 'NOT met'}; start-up "
        f"{start_up['ratio']:.2f}x the SciPy script, goal 1x {'met' if summary['startup_goal_met'] else 'NOT met'}"
        if path_ratio else "user path: not measured")
    for r in every_row:
        log(f"  L = {r['length']:g}, tolerance {r['tolerance']:g}: {r['ratio']:.0f}x DOP853, "
            + (f"{r['adaptive_over_fixed']:.2f}x the best fixed mesh" if r["adaptive_over_fixed"] else "no fixed mesh reached it")
            + f"; estimate / error {r['ours_estimate'] / r['ours_error'] if r['ours_error'] else float('inf'):.2g}")
    log(f"best case (fixed mesh, panels picked against the reference), worse scene {worse['scene']}: "
        + (f"{worse['ratio']:.0f}x" if worse["ratio"] else "not measured"))
    sg = summary["stability"]["goal"]
    log(f"stability (fig2b critical length through rods.compute): {sg['ours_seconds'] * 1e3:.3g} ms at relative error "
        f"{sg['ours_relative_error']:.2g}, goal {sg['goal_seconds'] * 1e3:g} ms {'met' if sg['goal_met'] else 'NOT met'}; "
        f"the brute force's best is {sg['brute_force_best_relative_error']:.2g} in {sg['brute_force_best_seconds']:.3g} s "
        f"({sg['ratio']:.0f}x the time)")
    sc = summary["sweep"]
    log(f"sweep: {sc['overhead_ms_per_point']:.2f} ms per point beyond the scenes (goal {sc['goal_ms']:g} ms "
        f"{'met' if sc['goal_met'] else 'NOT met'}), two workers {sc['speedup_two_workers']:.2f}x one")
    log("phases: " + ", ".join(f"{k} {v:.2f} s" for k, v in phases.items()))
    for warning in warnings:
        log(f"warning: {warning}")
    log(f"wrote {out}/work_precision.csv, work_precision.png, user_path.png, summary.json, RESULTS.md in {summary['seconds']:.1f} s")
    return 1 if strict and warnings else 0
