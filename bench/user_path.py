"""What a user runs, side by side with what a careful user would write instead.

Ours: `rods.compute(scene, want=["centerline"])` with the scene's samples and tolerance, the
whole path (validation, fields, the integrals, the sampled centerline), called again on the same
scene (what a loop or a sweep does; the first call, which also decides the mesh, is timed apart).
Beside it, the best case of the same method: the sampled centerline on the fewest equal panels
whose true error is within our estimate (the accuracy the scene vouches for). Theirs: SciPy's
DOP853 on the turning-angle system with a hand-written scalar right-hand side, built once outside
the timed call, asked for the same samples (`t_eval`), at the loosest rtol (half decades) whose
centerline meets the tolerance; and nested scipy.integrate.quad (x(L) alone). All are loop
medians (timeit's autorange, then repeats); ours, the fixed mesh and DOP853 take turns
(`side_by_side`), and their ratios are medians over the rounds of loops run back to back, so
that a swing of the machine's load moves both sides of a ratio alike. Error: the largest
|x - x_ref| over every 13th sample and the last, against 25-digit references.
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

import mpmath
import numpy

import rods
from simulate.solvers.centerline import axis_cosine, fixed_end_point, on_mesh
from simulate.solvers.spectral import at_samples, mesh

from .methods import _scalar_system
from .problems import SCENES, problem
from .reference import periodic_sampled, sampled

RTOLS = [10.0 ** (-k / 2) for k in range(8, 27)]  # 1e-4 ... 1e-13 in half decades
REPEATS = 5


def loop_seconds(call, repeats=REPEATS):
    """Median seconds per call over `repeats` loops, each as long as timeit's autorange makes it."""
    timer = timeit.Timer(call)
    number, _ = timer.autorange()
    return statistics.median(timer.repeat(repeats, number)) / number


def side_by_side(calls, repeats=REPEATS):
    """Seconds per call of each of `calls` (name -> call), timed in turns: every round runs each
    call's loop (as long as timeit's autorange makes it, found once), so that the machine's load
    drifts over all of them alike. Returns (name -> median seconds, name -> seconds in each round)."""
    timers = {name: timeit.Timer(call) for name, call in calls.items()}
    numbers = {name: timer.autorange()[0] for name, timer in timers.items()}
    rounds = {name: [] for name in calls}
    for _ in range(repeats):
        for name, timer in timers.items():
            rounds[name].append(timer.timeit(numbers[name]) / numbers[name])
    return {name: statistics.median(found) for name, found in rounds.items()}, rounds


def round_ratio(rounds, slower, faster):
    """The median over the rounds of slower / faster, the two loops of a round run back to back."""
    return statistics.median(a / b for a, b in zip(rounds[slower], rounds[faster]))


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


LENGTHS = {True: (130.0, 1e4), False: (130.0, 1e3, 1e4, 1e5)}
TOLERANCES = {True: (1e-8, 1e-10, 1e-12), False: (1e-6, 1e-8, 1e-10, 1e-12)}
PERIODS = {"fig2c": lambda: 50 * mpmath.pi}  # B = 1 + 0.1 sin(s / 25 + 2): references period by period


def sampled_reference(scene, at):
    """x at the points `at` (n, 3) to 25 digits, as floats: period by period where the rate is periodic."""
    exact = (periodic_sampled(problem(scene), PERIODS[scene.name], list(at)) if scene.name in PERIODS
             else sampled(problem(scene), at))
    return numpy.array([[float(v) for v in row] for row in exact])


def fixed_sampled(problem_, panels, samples):
    """The sampled centerline (3, n) on `panels` equal panels: the mesh built outside the timed call."""
    grid = mesh(numpy.linspace(0.0, problem_.length, panels + 1), samples)
    alpha, x0, rate = problem_.axis_angle, problem_.initial_radius, problem_.turning_rate
    z = axis_cosine(alpha) * samples
    return lambda: numpy.vstack([at_samples(grid, *(part[1:] for part in on_mesh(grid, rate, alpha, x0))), z])


def best_fixed(problem_, samples, target_error, error_of, most=1 << 16):
    """(panels, the sampled centerline's call, its error) of the fewest equal panels whose samples
    are within target_error: doubled until they are, then bisected (the error falls with the panels
    down to rounding)."""
    meets = lambda panels: error_of(fixed_sampled(problem_, panels, samples)()) <= target_error
    high = 1
    while not meets(high):
        if high >= most:
            return None, None, None
        high *= 2
    low = high // 2  # fails, or 0
    while high - low > 1:
        middle = (low + high) // 2
        low, high = (low, middle) if meets(middle) else (middle, high)
    solve = fixed_sampled(problem_, high, samples)
    return high, solve, error_of(solve())


def fixed_end_seconds(problem_, panels):
    """Seconds of x(L) alone on the same equal panels (centerline.fixed_end_point): what sampling adds."""
    return loop_seconds(lambda: fixed_end_point(problem_.turning_rate, problem_.axis_angle, problem_.initial_radius,
                                                problem_.length, panels))


def dop853_to(problem_, samples, tolerance, error_of, start):
    """DOP853 at the loosest half-decade rtol from `start` down to 1e-13 whose sampled centerline
    meets the tolerance; if none does, the most accurate of them, with met = False."""
    tried = []
    for rtol in [r for r in RTOLS if r <= start * (1 + 1e-9)]:
        solve = dop853_sampled(problem_, samples, rtol)
        started = timeit.default_timer()
        error = float(error_of(solve()[1:4]))
        tried.append((error, rtol, solve, timeit.default_timer() - started))
        if error <= tolerance:
            break
    error, rtol, solve, once = min(tried, key=lambda found: found[0])
    return {"rtol": rtol, "solve": solve, "once": once, "error": error, "met": error <= tolerance}


def row(name, length, tolerance=None, quad=True):
    """One scene at one length (and tolerance): rods.compute, the best fixed mesh and DOP853, all
    asked for the scene's samples."""
    scene = rods.load(SCENES / f"{name}.toml")
    scene = dataclasses.replace(scene, length=float(length), want=("centerline",),
                                tolerance=scene.tolerance if tolerance is None else float(tolerance))
    result = rods.compute(scene)
    samples = result.s
    check = numpy.unique(numpy.r_[numpy.arange(0, samples.size, 13), samples.size - 1])  # the error's samples
    exact = sampled_reference(scene, samples[check])
    error_of = lambda rows: float(numpy.abs(numpy.asarray(rows)[:, check].T - exact).max())  # rows: (3, samples)
    ours_error = error_of(result["centerline"].T)
    computed = result.summary["computed"]["centerline"]
    first = statistics.median(_first_call(scene) for _ in range(3))
    # the fixed mesh that reaches what the scene vouches for: a true error within our estimate
    panels, fixed, fixed_error = best_fixed(problem(scene), samples, computed["error_estimate"], error_of)
    theirs = dop853_to(problem(scene), samples, scene.tolerance, error_of, start=min(1e-4, 100 * scene.tolerance * 130.0 / length))
    calls = {"ours": lambda: rods.compute(scene)} | ({"fixed": fixed} if fixed else {})
    if theirs["once"] < 1.0:  # else a run of seconds is its own median, beside loops of ours
        calls["dop853"] = theirs["solve"]
    seconds, rounds = side_by_side(calls)
    ours_seconds, fixed_seconds = seconds["ours"], seconds.get("fixed")
    dop853_seconds = seconds.get("dop853", theirs["once"])
    ratio = round_ratio(rounds, "dop853", "ours") if "dop853" in rounds else dop853_seconds / ours_seconds
    careful = {"epsabs": None, "seconds": None, "error": None}
    if quad and length <= 1e3:  # nested quad costs the square of the panels: only the short rod
        for epsabs in EPSABS:
            solve = nested_quad(problem(scene), epsabs)
            error = float(numpy.abs(numpy.asarray(solve()) - exact[-1]).max())  # x(L) alone
            if error <= scene.tolerance:
                careful = {"epsabs": epsabs, "seconds": loop_seconds(solve, repeats=3), "error": error}
                break
    return {"scene": name, "length": float(length), "samples": int(samples.size), "tolerance": scene.tolerance,
            "ours_seconds": ours_seconds, "ours_first_call_seconds": first, "ours_error": ours_error,
            "ours_estimate": computed["error_estimate"], "ours_method": computed["method"],
            "fixed_panels": panels, "fixed_seconds": fixed_seconds, "fixed_error": fixed_error,
            "fixed_end_point_seconds": fixed_end_seconds(problem(scene), panels) if panels else None,
            "adaptive_over_fixed": round_ratio(rounds, "ours", "fixed") if fixed else None,
            "dop853_seconds": dop853_seconds, "dop853_error": theirs["error"], "dop853_rtol": theirs["rtol"],
            "dop853_met": theirs["met"], "ratio": ratio, "rounds": rounds,
            "quad_seconds": careful["seconds"], "quad_error": careful["error"], "quad_epsabs": careful["epsabs"]}


def _first_call(scene):
    """Seconds of rods.compute on a fresh copy of the scene: the decisions made, then the numbers."""
    fresh = dataclasses.replace(scene)
    started = timeit.default_timer()
    rods.compute(fresh)
    return timeit.default_timer() - started


def user_path(quick, log=print):
    """fig2c's user path over the lengths (the tolerance of the scene, 1e-10) and at L = 130 over
    the tolerances: (rows in L, rows in tolerance)."""
    in_length = [_logged(row("fig2c", length), log) for length in LENGTHS[quick]]
    in_tolerance = [_logged(row("fig2c", 130.0, tolerance, quad=False), log) for tolerance in TOLERANCES[quick]]
    return in_length, in_tolerance


def _logged(found, log):
    dop = (f"{found['dop853_seconds'] * 1e3:.3g} ms at rtol {found['dop853_rtol']:.2g}"
           + ("" if found["dop853_met"] else f" (misses the tolerance: {found['dop853_error']:.2g})"))
    log(f"  fig2c L = {found['length']:g}, tolerance {found['tolerance']:g}, {found['samples']} samples: rods.compute "
        f"{found['ours_seconds'] * 1e3:.3g} ms (first call {found['ours_first_call_seconds'] * 1e3:.3g} ms; error "
        f"{found['ours_error']:.2g}, estimate {found['ours_estimate']:.2g}); best fixed mesh "
        + (f"{found['fixed_seconds'] * 1e3:.3g} ms ({found['fixed_panels']} panels)" if found["fixed_seconds"] else "-")
        + f"; DOP853 {dop}: {found['ratio']:.0f}x"
        + (f"; nested quad {found['quad_seconds'] * 1e3:.3g} ms at epsabs {found['quad_epsabs']:.0e}" if found["quad_seconds"] else ""))
    return found


def worst_ratio(rows):
    measured = [r["ratio"] for r in rows if r["ratio"] is not None]
    return min(measured) if measured else None


def estimate_factors(rows):
    """estimate / true error of x(L) (>= 1 for an honest estimate; the estimate covers every sample)."""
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
