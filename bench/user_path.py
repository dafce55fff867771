"""What a user runs, side by side with what a careful user would write instead.

Ours: `rods.compute(scene, want=["centerline"])` with the scene's samples and tolerance, the
whole path (validation, fields, the adaptive integrals, the sampled centerline). Theirs: SciPy's
DOP853 on the turning-angle system with a hand-written scalar right-hand side, built once outside
the timed call, asked for the same samples (`t_eval`), at the loosest rtol (half decades) whose
end point meets the scene's tolerance. Both are timed as loop medians (timeit's autorange, then
five repeats). Error: max over components of |x(L) - x_ref(L)| against a mpmath reference.
"""
import dataclasses
import math
import re
import statistics
import subprocess
import sys
import tempfile
import timeit
from pathlib import Path

import numpy

import rods

from .methods import _scalar_system
from .problems import SCENES, problem
from .reference import reference

RTOLS = [10.0 ** (-k / 2) for k in range(12, 27)]  # 1e-6 ... 1e-13 in half decades
REPEATS = 5


def loop_seconds(call, repeats=REPEATS):
    """Median seconds per call over `repeats` loops, each as long as timeit's autorange makes it."""
    timer = timeit.Timer(call)
    number, _ = timer.autorange()
    return statistics.median(timer.repeat(repeats, number)) / number


def dop853_sampled(problem_, samples, rtol):
    """(the whole sampled solution, x(L)) from DOP853 with a scalar right-hand side built once."""
    from scipy.integrate import solve_ivp

    rhs, start = _scalar_system(problem_)
    start = numpy.asarray(start, dtype=float)
    scale = numpy.full(start.shape, max(problem_.initial_radius, 1e-300))
    scale[0] = 1.0

    def solve():
        solution = solve_ivp(rhs, (0.0, problem_.length), start, method="DOP853", rtol=rtol, atol=rtol * scale,
                             t_eval=samples)
        if solution.status != 0:
            raise ArithmeticError(f"DOP853 failed: {solution.message}")
        return solution.y
    return solve


EPSABS = [10.0 ** -k for k in range(6, 15)]


def nested_quad(problem_, epsabs):
    """x(L) the way a careful user writes it without an ODE solver: theta(s) by quad inside quad."""
    from scipy.integrate import quad

    rhs, start = _scalar_system(problem_)
    rate = lambda s: rhs(s, (0.0,))[0]  # theta'
    sa, ca = math.sin(problem_.axis_angle), math.cos(problem_.axis_angle)
    length = problem_.length

    def solve():
        theta = lambda s: quad(rate, 0.0, s, epsabs=epsabs, epsrel=0.0, limit=500)[0]
        sine = quad(lambda s: math.sin(theta(s)), 0.0, length, epsabs=epsabs, epsrel=0.0, limit=500)[0]
        cosine = quad(lambda s: math.cos(theta(s)), 0.0, length, epsabs=epsabs, epsrel=0.0, limit=500)[0]
        return [start[1] - sa * sine, sa * cosine, ca * length]
    return solve


def row(name, length, digits=25, points=28):
    """One scene at one length: ours and DOP853 to the scene's tolerance, with the same samples."""
    scene = rods.load(SCENES / f"{name}.toml")
    scene = dataclasses.replace(scene, length=float(length), want=("centerline",))
    exact = reference(problem(scene), digits=digits, points=points, check=False)
    target = [float(v) for v in exact.point]
    error_of = lambda point: max(abs(a - b) for a, b in zip(point, target))

    ours_call = lambda: rods.compute(scene)
    result = ours_call()
    ours_error = error_of(result["centerline"][-1])
    estimate = result.summary["computed"]["centerline"]["error_estimate"]
    ours_seconds = loop_seconds(ours_call)

    samples = result.s
    theirs = {"rtol": None, "seconds": None, "error": None}
    for rtol in RTOLS:
        solve = dop853_sampled(problem(scene), samples, rtol)
        error = error_of(solve()[1:4, -1])
        if error <= scene.tolerance:
            theirs = {"rtol": rtol, "seconds": loop_seconds(solve, repeats=3), "error": error}
            break
    ratio = theirs["seconds"] / ours_seconds if theirs["seconds"] else None
    careful = {"epsabs": None, "seconds": None, "error": None}
    if length <= 1e3:  # nested quad costs the square of the panels: only the short rod
        for epsabs in EPSABS:
            solve = nested_quad(problem(scene), epsabs)
            error = error_of(solve())
            if error <= scene.tolerance:
                careful = {"epsabs": epsabs, "seconds": loop_seconds(solve, repeats=3), "error": error}
                break
    return {"quad_seconds": careful["seconds"], "quad_error": careful["error"], "quad_epsabs": careful["epsabs"],"scene": name, "length": float(length), "samples": int(samples.size), "tolerance": scene.tolerance,
            "ours_seconds": ours_seconds, "ours_error": ours_error, "ours_estimate": estimate,
            "dop853_seconds": theirs["seconds"], "dop853_error": theirs["error"], "dop853_rtol": theirs["rtol"],
            "ratio": ratio, "reference_error": exact.error}


def user_path(quick, log=print):
    """The rows of the user path: fig2c at L = 130 (and 10^4 in a full run)."""
    lengths = (130.0,) if quick else (130.0, 1e4)
    rows = []
    for length in lengths:
        found = row("fig2c", length)
        rows.append(found)
        ratio = f"{found['ratio']:.1f}x" if found["ratio"] else "not measured"
        log(f"  user path fig2c L = {length:g}, {found['samples']} samples: rods.compute {found['ours_seconds'] * 1e3:.3g} ms "
            f"(error {found['ours_error']:.2g}, estimate {found['ours_estimate']:.2g}); DOP853 "
            + (f"{found['dop853_seconds'] * 1e3:.3g} ms at rtol {found['dop853_rtol']:.2g}" if found["dop853_seconds"] else "-")
            + f": {ratio}"
            + (f"; nested quad {found['quad_seconds'] * 1e3:.3g} ms at epsabs {found['quad_epsabs']:.0e} (error {found['quad_error']:.2g})"
               if found["quad_seconds"] else ""))
    return rows


def worst_ratio(rows):
    measured = [r["ratio"] for r in rows if r["ratio"] is not None]
    return min(measured) if measured else None


def estimate_factors(rows):
    """estimate / true error of our runs (>= 1 for an honest estimate)."""
    return [r["ours_estimate"] / r["ours_error"] if r["ours_error"] > 0 else math.inf for r in rows]


STARTUP_SCRIPT = """
import numpy
from scipy.integrate import solve_ivp

strength, b0, b1, sa, ca, x0, length = {constants}
def rhs(s, y):
    return [strength / (b0 + b1 * numpy.sin(0.04 * s + 2)), -sa * numpy.sin(y[0]), sa * numpy.cos(y[0]), ca]
samples = numpy.linspace(0.0, length, 1301)
solution = solve_ivp(rhs, (0.0, length), [0.0, x0, 0.0, 0.0], method="DOP853", rtol=3.2e-10, atol=3.2e-10 * x0, t_eval=samples)
numpy.savetxt("{out}", numpy.column_stack([samples, *solution.y[1:]]), delimiter=",", header="s,x,y,z", comments="")
"""


def startup(repeats=5):
    """Whole processes: `rods scene` on a centerline-only fig2c against the minimal SciPy script that
    writes the same 1301 samples (DOP853 at the rtol the user path needs); medians of `repeats` runs."""
    scene = rods.load(SCENES / "fig2c.toml")
    fields = problem(dataclasses.replace(scene, want=("centerline",)))
    b0, b1 = 1.0, 0.1  # fig2c: B = 1 + 0.1 sin(0.04 s + 2)
    strength = float(fields.turning_rate(numpy.array([0.0]))[0]) * float(scene.bending(numpy.array([0.0]))[0])
    constants = (strength, b0, b1, math.sin(fields.axis_angle), math.cos(fields.axis_angle), fields.initial_radius, scene.length)
    text, count = re.subn(r"(?m)^want = \[.*\]$", 'want = ["centerline"]', (SCENES / "fig2c.toml").read_text())
    if count != 1:
        raise ValueError("fig2c.toml has no single `want = [...]` line to replace")
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        (folder / "fig2c.toml").write_text(text)
        (folder / "script.py").write_text(STARTUP_SCRIPT.format(constants=repr(constants), out=str(folder / "scipy.csv")))
        commands = {"rods scene": [sys.executable, "-m", "rods", "scene", str(folder / "fig2c.toml"), "--out", str(folder / "out")],
                    "SciPy script": [sys.executable, str(folder / "script.py")]}
        times = {name: [] for name in commands}
        for _ in range(repeats):
            for name, command in commands.items():
                started = timeit.default_timer()
                subprocess.run(command, check=True, capture_output=True)
                times[name].append(timeit.default_timer() - started)
        ours = numpy.loadtxt(folder / "out" / "fig2c" / "centerline.csv", delimiter=",", skiprows=1)
        theirs = numpy.loadtxt(folder / "scipy.csv", delimiter=",", skiprows=1)
    seconds = {name: statistics.median(found) for name, found in times.items()}
    return {"rods_scene_seconds": seconds["rods scene"], "scipy_script_seconds": seconds["SciPy script"],
            "ratio": seconds["rods scene"] / seconds["SciPy script"],
            "samples_agree_to": float(numpy.max(numpy.abs(ours - theirs)))}
