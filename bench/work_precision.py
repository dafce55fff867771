"""Work-precision sweeps: end-point error against a 50-digit reference, wall time and evaluations."""
import time
from dataclasses import dataclass

import mpmath

from .methods import METHODS
from .problems import shipped
from .reference import reference
from .timing import measure

TOLERANCES = [10.0 ** -k for k in range(3, 14)]  # rtol for SciPy
FINE_TOLERANCES = [10.0 ** (-k / 2) for k in range(6, 27)]  # DOP853: half decades, so its cheapest run to 1e-10 is not overstated


@dataclass
class Record:
    scene: str
    method: str
    setting: float
    error: float
    seconds: float
    evaluations: int
    runs: int


@dataclass
class Case:
    """A scene and the settings each method sweeps (loose to tight)."""
    name: str
    build: object  # () -> Problem
    sweeps: dict
    check_reference: bool = True


def _scaled(values, factor):
    return [max(1, int(round(v * factor))) for v in values]


def cases(quick):
    long_factor = 1e4 / 130
    if quick:
        near = FINE_TOLERANCES[12:16]  # 1e-9 ... 10^-10.5: where DOP853 crosses 1e-10
        short = {"spectral": [1, 2, 4, 8], "spectral-adaptive": [1e-6, 1e-12], "magnus": [1000, 4000],
                 "DOP853": near, "DOP853-scalar-rhs": near, "RK45": [1e-6], "Radau": [1e-6],
                 "DOP853-frenet-serret": [1e-8], "mpmath": [15, 30]}
        return [Case("fig2b", lambda: shipped("fig2b"), short, check_reference=False),
                Case("fig2c", lambda: shipped("fig2c"), short),
                Case("fig1", lambda: shipped("fig1"), {k: short[k] for k in ("spectral", "magnus", "DOP853-scalar-rhs")})]
    short = {"spectral": [1, 2, 3, 4, 6, 8, 12, 16, 24, 32], "spectral-adaptive": [1e-4, 1e-6, 1e-8, 1e-10, 1e-12],
             "magnus": [250, 500, 1000, 2000, 4000, 8000, 16000, 32000],
             "DOP853": FINE_TOLERANCES, "DOP853-scalar-rhs": FINE_TOLERANCES, "RK45": TOLERANCES, "Radau": TOLERANCES,
             "DOP853-frenet-serret": TOLERANCES, "mpmath": [15, 20, 30, 50]}
    long = {"spectral": _scaled([2, 4, 8, 16, 32], long_factor), "spectral-adaptive": [1e-4, 1e-6, 1e-8, 1e-10],
            "magnus": _scaled([1000, 4000, 16000, 64000], long_factor),
            "DOP853": TOLERANCES, "DOP853-scalar-rhs": TOLERANCES, "RK45": TOLERANCES[:4], "Radau": TOLERANCES[:3],
            "mpmath": [15]}
    return [Case("fig2b", lambda: shipped("fig2b"), short), Case("fig2c", lambda: shipped("fig2c"), short),
            Case("fig1", lambda: shipped("fig1"), short),
            Case("fig2b_long", lambda: shipped("fig2b", length=1e4, label="fig2b_long"), long, check_reference=False)]


def _error(point, exact):
    with mpmath.workdps(70):
        return float(max(abs(mpmath.mpf(a) - b) for a, b in zip(point, exact)))


def sweep(case, budget, log=print):
    """Records of every method and setting of one case, the reference, and notes on skipped settings."""
    problem = case.build()
    exact = reference(problem, check=case.check_reference)
    log(f"  {case.name}: reference {exact.method}, error <= {exact.error:.2g}"
        + (f", closed form vs quadrature {exact.check:.2g}" if exact.check is not None else ""))
    records, notes = [], []
    for method, settings in case.sweeps.items():
        solve = METHODS[method]
        started = time.perf_counter()
        for setting in settings:
            timing = measure(lambda: solve(problem, setting), budget=budget)
            point, evaluations = timing.result
            if timing.seconds is None:
                notes.append(f"{case.name} {method} {setting:g}: one run took {timing.warm_up:.1f} s, over the "
                             f"{budget:g} s budget; tighter settings skipped")
                log(f"    {notes[-1]}")
                break
            records.append(Record(case.name, method, setting, _error(point, exact.point), timing.seconds,
                                  int(evaluations), timing.runs))
        done = [r for r in records if r.method == method]
        log(f"    {method}: {len(done)} settings in {time.perf_counter() - started:.1f} s"
            + (f", best error {min(r.error for r in done):.2g}" if done else ""))
    return records, exact, notes


def cheapest(records, scene, method, threshold):
    """The fastest record of a method on a scene whose error is at most threshold, or None."""
    good = [r for r in records if r.scene == scene and r.method == method and r.error <= threshold]
    return min(good, key=lambda r: r.seconds) if good else None


def headline(records, scenes=("fig2b", "fig2c"), ours="spectral", baseline="DOP853-scalar-rhs", ours_error=1e-12,
             baseline_error=1e-10):
    """time(DOP853 to baseline_error) / time(ours to ours_error) on each scene, and the worse of them.

    The baseline is DOP853 with the hand-written scalar right-hand side, the faster of its two.
    """
    rows = []
    for scene in scenes:
        mine, theirs = cheapest(records, scene, ours, ours_error), cheapest(records, scene, baseline, baseline_error)
        row = {"scene": scene, "ours_method": ours, "dop853_method": baseline, "ours_error": ours_error, "dop853_error": baseline_error,
               "ours_seconds": mine.seconds if mine else None, "ours_setting": mine.setting if mine else None,
               "dop853_seconds": theirs.seconds if theirs else None, "dop853_rtol": theirs.setting if theirs else None}
        row["ratio"] = theirs.seconds / mine.seconds if mine and theirs else None
        rows.append(row)
    measured = [row for row in rows if row["ratio"] is not None]
    worse = min(measured, key=lambda row: row["ratio"]) if len(measured) == len(rows) else next(r for r in rows if r["ratio"] is None)
    return worse, rows


def unvouched(records, tolerance_method="spectral-adaptive"):
    """Adaptive runs whose measured error exceeds the tolerance they were asked for."""
    return [r for r in records if r.method == tolerance_method and r.error > r.setting]


def as_rows(records):
    return [[r.scene, r.method, f"{r.setting:g}", f"{r.error:.3e}", f"{r.seconds:.6g}", str(r.evaluations), str(r.runs)]
            for r in records]


def table(records):
    """A plain-text table: one line per record."""
    header = ["scene", "method", "setting", "error", "seconds", "evaluations", "runs"]
    rows = as_rows(records)
    widths = [max(len(h), *(len(row[i]) for row in rows)) if rows else len(h) for i, h in enumerate(header)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths))]
    lines += ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)) for row in rows]
    return "\n".join(lines)


