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
from . import design as design_bench
from . import closed_ring as closed_ring_bench
from . import stability as stability_bench
from . import sweep as sweep_bench
from .figure import user_path_png, work_precision_png
from .user_path import estimate_factors, startup, user_path, worst_ratio
from .work_precision import as_rows, cases, headline, sweep, table, unvouched

BUDGET = {True: 5.0, False: 30.0}  # seconds one run may take before tighter settings are skipped
PACKAGES = ("numpy", "scipy", "mpmath", "sympy", "matplotlib", "threadpoolctl", "python-flint")


def blas_threads():
    """[{library, api, threads}] of the BLAS/OpenMP pools numpy uses (threadpoolctl), or None without it."""
    import numpy  # noqa: F401  (its BLAS is loaded on import)

    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return None
    return [{"library": i.get("prefix"), "api": i.get("internal_api"), "threads": i.get("num_threads")}
            for i in threadpool_info()]


def load_average():
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def machine():
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {"cores": os.cpu_count(), "platform": platform.platform(), "processor": platform.machine(),
            "python": platform.python_version(), "packages": versions, "blas_threads": blas_threads(),
            "load_average_start": load_average()}


def plain(value):
    """JSON-ready: numpy scalars to Python numbers, recursively."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        return value.item()
    return value


def goal_rows(path_rows, jacobi, design, sweep, closed=None):
    """Every goal of the bench: {goal, measured, target, kind (at least / at most), met}."""
    found = []

    def add(text, measured, target, at_least):
        met = None if measured is None else (measured >= target if at_least else measured <= target)
        found.append({"goal": text, "measured": measured, "target": target,
                      "kind": "at least" if at_least else "at most", "met": met})

    for r in path_rows:
        if r.get("goal") is not None:
            add(f"fig2c L = {r['length']:g} ({r['samples']} samples), new scene: DOP853 / rods.compute", r["ratio"],
                r["goal"], True)
    for r in path_rows:
        if r.get("script_goal") is not None:
            add(f"fig2c L = {r['length']:g}, new scene: rods.compute / the closed-form Gauss-Legendre script",
                r["over_script"], r["script_goal"], False)
    if jacobi is not None:
        add("fig2b critical length to 1e-10, new scene: hand-written Jacobi system on DOP853 / rods.compute",
            jacobi["ratio"] if jacobi["ours_error"] <= 1e-10 * jacobi["ours_critical_length"] else 0.0, jacobi["goal"], True)
    if design is not None:
        add("inverse-nucleosome, new scene: the design / its forward centerline", design["ratio"], design["goal"], False)
    if sweep is not None:
        add(f"{sweep['study']}: run_sweep per point / a plain loop over new scenes", sweep["sweep_over_direct"],
            sweep["goal"], False)
    for name, r in (closed or {}).items():
        if r.get("goal") is not None:
            add(f"{name} closed-rod stability, new scene: seconds", r["seconds"], r["goal"], False)
    return found


def _csv(records):
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(["scene", "method", "setting", "error", "seconds", "evaluations", "runs"])
    writer.writerows(as_rows(records))
    return text.getvalue()


def _cell(value, spec):
    return "-" if value is None else format(value, spec)


def _user_path_table(rows):
    lines = ["| L | samples | tolerance | new scene (s) | DOP853 / new scene | goal | repeated call (s) | DOP853 / repeated | "
             "error | estimate | script (s) | its points a gap | new scene / script | best fixed mesh (s) | its panels | "
             "DOP853 (s) | DOP853 rtol | DOP853 error | rounds | nested quad (s) |",
             "|" + "---|" * 20]
    for r in rows:
        lines.append(f"| {r['length']:g} | {r['samples']} | {r['tolerance']:g} | {r['new_seconds']:.3g} | {r['ratio']:.3g} | "
                     f"{'-' if r['goal'] is None else format(r['goal'], 'g') + ('x met' if r['goal_met'] else 'x NOT met')} | "
                     f"{r['repeated_seconds']:.3g} | {r['repeated_ratio']:.3g} | {r['ours_error']:.2g} | {r['ours_estimate']:.2g} | "
                     f"{_cell(r['script_seconds'], '.3g')} | {_cell(r['script_points'], 'd')} | {_cell(r['over_script'], '.3g')} | "
                     f"{_cell(r['fixed_seconds'], '.3g')} | {_cell(r['fixed_panels'], 'd')} | {r['dop853_seconds']:.3g} | "
                     f"{r['dop853_rtol']:.2g} | {r['dop853_error']:.2g}{'' if r['dop853_met'] else '*'} | "
                     f"{len(r['rounds']['new'])} | {_cell(r['quad_seconds'], '.3g')} |")
    return lines


def _goals_table(goals):
    lines = ["| goal | measured | target | met |", "|---|---|---|---|"]
    for g in goals:
        lines.append(f"| {g['goal']} | {_cell(g['measured'], '.3g')} | {g['kind']} {g['target']:g} | "
                     f"{'-' if g['met'] is None else 'met' if g['met'] else 'NOT met'} |")
    return lines


def _markdown(records, summary):
    top = summary["headline"]
    ratio = f"{top['ratio']:.0f}x" if top["ratio"] is not None else "not measured"
    info = summary["machine"]
    versions = ", ".join(f"{k} {v}" for k, v in info["packages"].items() if v)
    threads = info["blas_threads"]
    blas = ("threadpoolctl not installed" if threads is None else
            ", ".join(f"{t['library']} ({t['api']}) {t['threads']} threads" for t in threads) or "none loaded")
    jacobi, design, sc = summary["stability"]["new_scene"], summary["design"], summary["sweep"]
    lines = [
        f"# Benchmark results ({'quick' if summary['quick'] else 'full'} run)", "",
        f"Machine: {info['cores']} cores, {info['processor']}, {info['platform']}; Python {info['python']}; {versions}. "
        f"BLAS: {blas}. Load average (1, 5, 15 min) at the start {info['load_average_start']}, at the end "
        f"{summary['load_average_end']}: on a shared machine the absolute times are noisy; the ratios, each measured "
        "in turns (the two loops of a round back to back, the median over the rounds), much less so.", "",
        "## Goals", "", *_goals_table(summary["goals"]), "",
        "## The user path: a new scene", "",
        "New scene: `rods.compute(rods.loads(text))` with a new text every call (another name, an irrelevant last digit "
        "of the torsional moment), nothing kept between calls: the headline. Repeated call: `rods.compute(scene)` again "
        "on the same Scene object (a labelled row beside it; it reuses what the first call decided). Beside them, in "
        "turns: DOP853 with a hand-written scalar right-hand side built once, asked for the same samples, at the "
        "loosest rtol whose samples meet the tolerance (marked * where none down to 1e-13 does: its most accurate "
        "run); the closed-form Gauss-Legendre script (theta in closed form, x by Gauss-Legendre points on every gap "
        "between samples summed cumulatively, at the fewest points a gap that meet the tolerance; no error "
        "estimate); the best fixed mesh of our method (the fewest equal panels whose true error is within our "
        "estimate, built outside the timed call). Samples: 1301 at L = 130, one every 0.1 beyond.", "",
        "### Scaling in L (tolerance 1e-10)", "", *_user_path_table(summary["user_path"]), "",
        "### Scaling in tolerance (L = 130)", "", *_user_path_table(summary["user_path_tolerance"]), "",
        "Nested quad: x(L) alone (not the samples) by scipy.integrate.quad over theta(s), itself a quad, at the "
        "loosest decade of epsabs that meets the tolerance (L <= 1e3 only: its cost grows with the square of L).", "",
        f"Start-up, whole processes (medians): `rods scene` on a centerline-only fig2c {summary['startup']['rods_scene_seconds']:.3g} s, "
        f"the minimal SciPy script writing the same samples {summary['startup']['scipy_script_seconds']:.3g} s: "
        f"{summary['startup']['ratio']:.2f}x (goal: at most 1x, {'met' if summary['startup_goal_met'] else 'NOT met'}).", "",
        "## Stability: the critical length of fig2b", "",
        f"New scene (stability only) {jacobi['new_seconds'] * 1e3:.3g} ms (repeated call {jacobi['repeated_seconds'] * 1e3:.3g} ms), "
        f"critical length {jacobi['ours_critical_length']!r}, error {jacobi['ours_error']:.2g} (estimate {jacobi['ours_estimate']:.2g}); "
        f"the hand-written Jacobi system on DOP853 at rtol {jacobi['jacobi_rtol']:.2g} {jacobi['jacobi_seconds'] * 1e3:.3g} ms, "
        f"error {jacobi['jacobi_error']:.2g}{'' if jacobi['jacobi_met'] else ' (misses 1e-10)'}: {jacobi['ratio']:.3g}x a new scene "
        f"(goal at least {jacobi['goal']:g}x, {'met' if jacobi['goal_met'] else 'NOT met'}), {jacobi['repeated_ratio']:.3g}x a repeated call. "
        f"Reference {summary['stability']['reference']!r} (the same search on a four times finer first mesh). The brute force "
        "(shooting on the nonlinear statics, finite differences):", "",
        "| method | setting | critical length | error | estimate | seconds |", "|---|---|---|---|---|---|",
        *[f"| {r['method']} | {r['setting']:g} | {r['critical_length']!r} | {r['error']:.2g} | "
          f"{'-' if r['estimate'] is None else format(r['estimate'], '.2g')} | {r['seconds']:.3g} |" for r in summary["stability"]["rows"]],
        "",
        "## Inverse design", "",
        f"inverse-nucleosome as a new scene (its quantities but the figure) {design['design_seconds'] * 1e3:.3g} ms, its forward "
        f"centerline (planar, B = 1 / k_target, a new scene) {design['forward_seconds'] * 1e3:.3g} ms: {design['ratio']:.3g}x "
        f"(goal at most {design['goal']:g}x, {'met' if design['goal_met'] else 'NOT met'}). With its figure: "
        f"{design['with_figure_seconds']:.3g} s, {design['figure_over_design']:.3g}x the design: the time goes to matplotlib "
        "(drawing, tight_layout, PNG; its import adds about 2 s to a fresh process).", "",
        "## Closed rods' stability", "",
        "New scenes (stability only), in turns: " + ", ".join(
            f"{name} {r['seconds'] * 1e3:.3g} ms ({'stable' if r['closed_stable'] else 'unstable' if r['closed_stable'] is False else 'undecided'}"
            f", index {r['constrained_index']})" for name, r in summary["closed_rings"].items()) + ".", "",
        "## rods sweep", "",
        f"{sc['study']}, {sc['points']} points: a plain loop over the new scenes {sc['direct_ms_per_point']:.3g} ms a point, "
        f"`run_sweep` in process {sc['sweep_ms_per_point']:.3g} ms a point: {sc['sweep_over_direct']:.3f}x (goal at most "
        f"{sc['goal']:g}x, {'met' if sc['goal_met'] else 'NOT met'}); two workers {sc['speedup_two_workers']:.2f}x one (pool "
        f"start-up included). The figure, drawn after the timed points from the table: {sc['figure_seconds']:.3g} s.", "",
    ]
    if summary["stability_map"] is not None:
        m = summary["stability_map"]
        lines += [f"Stability map: {m['side']} x {m['side']} = {m['points']} points (k_F(0) and the depth of a soft spot), "
                  + "; ".join(f"{w} worker{'s' if w > 1 else ''} {m[f'workers_{w}']['seconds']:.3g} s, "
                              f"{m[f'workers_{w}']['points_per_second']:.3g} points/s" for w in (1, 2))
                  + f"; {m['workers_1']['critical']} points with a critical length, {m['workers_1']['failed_points']} failed.", ""]
    else:
        lines += ["Stability map: full run only.", ""]
    lines += [
        "## The best case", "",
        f"Headline of the work-precision sweeps (the worse of {', '.join(r['scene'] for r in summary['headline_by_scene'])}): "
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
    lines += [f"| {k} | {v:.2f} |" for k, v in summary["phases"].items()] or ["| (full run only) | - |"]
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
    about = machine()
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
    log("user path (a new scene, the repeated call, DOP853, the closed-form script, the best fixed mesh; the same samples):")
    path_rows, tolerance_rows = user_path(quick, log=log)
    every_row = path_rows + tolerance_rows
    log("start-up (whole processes, centerline-only fig2c):")
    start_up = startup(repeats=3 if quick else 5)
    log(f"  rods scene {start_up['rods_scene_seconds']:.3g} s, the minimal SciPy script {start_up['scipy_script_seconds']:.3g} s: "
        f"{start_up['ratio']:.2f}x (samples agree to {start_up['samples_agree_to']:.2g})")
    log("critical length of fig2b (a new scene against the hand-written Jacobi system and DOP853 shooting):")
    reference, stability_rows = stability_bench.rows(quick)
    stability_rows = [{k: (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v) for k, v in r.items()}
                      for r in stability_rows]
    stability_goal = {k: (bool(v) if k == "goal_met" else float(v) if v is not None else None)
                      for k, v in stability_bench.goal(stability_rows).items()}
    jacobi = plain(stability_bench.new_scene_row(reference, quick))
    log(f"  new scene {jacobi['new_seconds'] * 1e3:.3g} ms, hand-written Jacobi on DOP853 (rtol {jacobi['jacobi_rtol']:.2g}) "
        f"{jacobi['jacobi_seconds'] * 1e3:.3g} ms: {jacobi['ratio']:.3g}x")
    for r in stability_rows:
        log(f"  {r['method']} {r['setting']:g}: {r['critical_length']!r} (error {r['error']:.2g}) in {r['seconds'] * 1e3:.3g} ms")
    log("inverse design (inverse-nucleosome against its forward centerline, new scenes):")
    designed = plain(design_bench.measure(quick))
    log(f"  design {designed['design_seconds'] * 1e3:.3g} ms, forward {designed['forward_seconds'] * 1e3:.3g} ms: "
        f"{designed['ratio']:.3g}x; with the figure {designed['with_figure_seconds']:.3g} s")
    log("closed rods' stability (new scenes, in turns):")
    closed = plain(closed_ring_bench.measure(quick))
    log("  " + ", ".join(f"{name} {r['seconds'] * 1e3:.3g} ms" for name, r in closed.items()))
    log("rods sweep (per point against a plain loop, two workers; the figure after the points):")
    sweep_costs = plain(sweep_bench.measure(quick))
    log(f"  {sweep_costs['points']} points: direct {sweep_costs['direct_seconds']:.3g} s, in process "
        f"{sweep_costs['in_process_seconds']:.3g} s ({sweep_costs['sweep_over_direct']:.3f}x), two workers "
        f"{sweep_costs['two_workers_seconds']:.3g} s; figure {sweep_costs['figure_seconds']:.3g} s")
    the_map = None
    if not quick:
        log(f"stability map ({sweep_bench.MAP_SIDE} x {sweep_bench.MAP_SIDE}, one and two workers):")
        the_map = plain(sweep_bench.stability_map())
        log(f"  one worker {the_map['workers_1']['seconds']:.3g} s, two {the_map['workers_2']['seconds']:.3g} s")
    log("symbolic phases and kernel throughput:")
    phases = {} if quick else costs.phase_seconds()  # the derivation and the checks: full run only
    rates = costs.throughput(points=10 ** 5 if quick else 10 ** 6, mp_points=10 ** 3 if quick else 10 ** 5)
    warnings = [f"{r.scene} spectral-adaptive asked for {r.setting:g} returned an error of {r.error:.3g}"
                for r in unvouched(records)]
    warnings += [f"reference for {name} is only good to {ref['error']:.2g}" for name, ref in references.items()
                 if ref["error"] > 1e-30]
    if worse["ratio"] is None:
        warnings.append(f"headline not measured on {worse['scene']}: no run of one of the two methods reached its error")
    goals = plain(goal_rows(path_rows, jacobi, designed, sweep_costs, closed))
    summary = plain({"goals": goals, "goals_met": all(g["met"] for g in goals),
                     "user_path": path_rows, "user_path_tolerance": tolerance_rows, "user_path_ratio": worst_ratio(path_rows),
                     "user_path_estimate_factors": estimate_factors(every_row),
                     "stability": {"scene": "fig2b", "reference": float(reference), "rows": stability_rows,
                                   "goal": stability_goal, "new_scene": jacobi},
                     "design": designed, "closed_rings": closed, "sweep": sweep_costs, "stability_map": the_map, "startup": start_up,
                     "headline": worse, "headline_by_scene": by_scene, "headline_kernel_rhs": kernel_rhs, "quick": quick,
                     "startup_goal_met": start_up["ratio"] <= 1.0,
                     "phases": phases, "throughput": rates, "references": references, "machine": about,
                     "load_average_end": load_average(),
                     "warnings": warnings, "notes": notes, "seconds": round(time.perf_counter() - started, 3)})
    write_atomic(out / "work_precision.csv", _csv(records))
    write_atomic(out / "work_precision.png", work_precision_png(records))
    if path_rows:
        write_atomic(out / "user_path.png", user_path_png(path_rows, tolerance_rows))
    write_atomic(out / "RESULTS.md", _markdown(records, summary))
    write_atomic(out / "summary.json", json.dumps(summary, indent=2) + "\n")

    log(table(records))
    log("")
    for g in goals:
        log(f"goal: {g['goal']}: {_cell(g['measured'], '.3g')} ({g['kind']} {g['target']:g}) "
            f"{'-' if g['met'] is None else 'met' if g['met'] else 'NOT met'}")
    for r in every_row:
        log(f"  L = {r['length']:g}, tolerance {r['tolerance']:g}: new scene {r['ratio']:.3g}x DOP853 (repeated call "
            f"{r['repeated_ratio']:.3g}x); estimate / error {r['ours_estimate'] / r['ours_error'] if r['ours_error'] else float('inf'):.2g}")
    log(f"best case (fixed mesh, panels picked against the reference), worse scene {worse['scene']}: "
        + (f"{worse['ratio']:.0f}x" if worse["ratio"] else "not measured"))
    log(f"load average at the start {about['load_average_start']}, at the end {summary['load_average_end']}; "
        f"BLAS threads {about['blas_threads']}")
    log("phases: " + (", ".join(f"{k} {v:.2f} s" for k, v in phases.items()) or "full run only"))
    for warning in warnings:
        log(f"warning: {warning}")
    log(f"wrote {out}/work_precision.csv, work_precision.png, user_path.png, summary.json, RESULTS.md in {summary['seconds']:.1f} s")
    return 1 if strict and warnings else 0
