"""What a user runs, side by side with what a careful user would write instead.

The headline is a NEW scene: `rods.compute(rods.loads(text))` with a new text on every call (the
scene's name and an irrelevant last digit of its torsional moment change, so nothing a scene decides
can be reused), nothing kept between calls: what every scene a user writes, every variation in a
notebook and every point of a sweep pays. A repeated call on the same Scene object is a labelled
row beside it. Beside them: the best fixed mesh of the same method (the fewest equal panels whose
true error is within our estimate, the mesh built outside the timed call); SciPy's DOP853 on the
turning-angle system with a hand-written scalar right-hand side built once, asked for the same
samples (`t_eval`), at the loosest rtol (half decades) whose samples meet the tolerance; the
closed-form Gauss-Legendre script (theta by its closed form on fig2c, x by Gauss-Legendre points
summed cumulatively over the gaps between samples, at the fewest points per gap that meet the
tolerance); and nested scipy.integrate.quad (x(L) alone, L <= 1e3). All are loop medians
(timeit's autorange, then repeats) taken in turns (`side_by_side`), and each ratio is the median
over the rounds of loops run back to back, so that a swing of the machine's load moves both sides
of a ratio alike. Error: the largest |x - x_ref| over every 13th sample (sparser beyond 13,000
samples) and the last, against 25-digit references.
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


def side_by_side(calls, repeats=REPEATS, numbers=None):
    """Seconds per call of each of `calls` (name -> call), timed in turns: every round runs each
    call's loop (as long as timeit's autorange makes it, found once, unless `numbers` gives its
    length), so that the machine's load drifts over all of them alike. Returns (name -> median
    seconds, name -> seconds in each round)."""
    timers = {name: timeit.Timer(call) for name, call in calls.items()}
    given = numbers or {}
    numbers = {name: given[name] if name in given else timer.autorange()[0] for name, timer in timers.items()}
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
SPACING = 0.1  # samples every 0.1 beyond L = 130 (1301 samples at L = 130)
GOALS = {130.0: 20.0, 1e4: 200.0, 1e5: 200.0}  # at least this many times DOP853, new scene, tolerance 1e-10
OVER_SCRIPT = 2.0  # a new scene at most this many times the closed-form Gauss-Legendre script, every L
SLOW_SECONDS = 5.0  # a call this slow is run once per round, in fewer rounds
PERIODS = {"fig2c": lambda: 50 * mpmath.pi}  # B = 1 + 0.1 sin(s / 25 + 2): references period by period
FIG2C = (1.0, 0.1, 0.04, 2.0)  # B = a + b sin(c s + d)


def fewest(meets, most):
    """The smallest n in [1, most] with meets(n), for a meets that stays true once it holds; None if
    meets(most) is false. Doubles until it holds, then bisects between the last failure and it."""
    high = 1
    while not meets(high):
        if high >= most:
            return None
        high = min(2 * high, most)
    low = high // 2 if high > 1 else 0  # meets(low) is false (or low is 0)
    while high - low > 1:
        middle = (low + high) // 2
        low, high = (low, middle) if meets(middle) else (middle, high)
    return high


def scene_text(name, length, tolerance=None, samples=None):
    """The scene file's text asking for the centerline only, at this length, tolerance and samples."""
    text = (SCENES / f"{name}.toml").read_text()
    changes = {r"(?m)^want = \[.*\]$": 'want = ["centerline"]', r"(?m)^length = .*$": f"length = {float(length)!r}"}
    if tolerance is not None:
        changes[r"(?m)^tolerance = .*$"] = f"tolerance = {float(tolerance)!r}"
    if samples is not None:
        changes[r"(?m)^samples = .*$"] = f"samples = {int(samples)}"
    for pattern, replacement in changes.items():
        text, count = re.subn(pattern, replacement, text)
        if count != 1:
            raise ValueError(f"{name}.toml has no single line matching {pattern!r}")
    return text


def variant(text, k, key="torsional_moment"):
    """The k-th new scene from `text`: `key` scaled by (1 + k 2^-48), an irrelevant last digit, so that
    nothing decided for one scene (its tree, its numbers) is the same for the next."""
    def scaled(found):
        return f"{found.group(1)}{float(found.group(2)) * (1 + k * 2.0 ** -48)!r}"
    changed, count = re.subn(rf"(?m)^({re.escape(key)} = \"?)([-+0-9.eE]+)", scaled, text)  # a number or a quoted one with units
    if count != 1:
        raise ValueError(f"the scene text has no single `{key} = <number>` line")
    return changed


def new_scene(text, key="torsional_moment", want=None):
    """A call that computes a new scene from `text` each time: rods.compute(rods.loads(variant))."""
    count = iter(range(1, 1 << 62))

    def call():
        k = next(count)
        return rods.compute(rods.loads(variant(text, k, key), f"new-{k}.toml"), want)
    return call


def samples_for(length):
    """1301 samples at L = 130, else one every SPACING."""
    return 1301 if length == 130.0 else int(round(length / SPACING)) + 1


def check_points(count):
    """The samples the error is measured at: every 13th (sparser beyond 13,000 samples) and the last."""
    stride = max(13, count // 1000)
    return numpy.unique(numpy.r_[numpy.arange(0, count, stride), count - 1])


def closed_form_theta(strength, profile=FIG2C):
    """theta(s) = strength int_0^s dt / (a + b sin(c t + d)) in closed form (a > |b|)."""
    a, b, c, d = profile
    r = math.sqrt(a * a - b * b)
    antiderivative = lambda v: (v - 2 * numpy.arctan(b * numpy.sin(v) / (a + r + b * numpy.cos(v)))) / r  # of 1/(a + b cos v)
    return lambda s: strength * (antiderivative(c * s + d - math.pi / 2) - antiderivative(d - math.pi / 2)) / c


def gauss_legendre_script(problem_, samples, points, profile=FIG2C):
    """The careful user's script: theta in closed form, x and y by `points` Gauss-Legendre points on
    every gap between samples, summed cumulatively; (3, n) like the others."""
    strength = float(problem_.turning_rate(numpy.array([0.0]))[0]) * (profile[0] + profile[1] * math.sin(profile[3]))
    theta = closed_form_theta(strength, profile)
    sa, ca, x0 = math.sin(problem_.axis_angle), math.cos(problem_.axis_angle), problem_.initial_radius
    nodes, weights = numpy.polynomial.legendre.leggauss(points)
    half = numpy.diff(samples)[:, None] / 2

    def solve():
        angle = theta(samples[:-1, None] + half * (1 + nodes))
        dx = (numpy.sin(angle) @ weights) * half[:, 0]
        dy = (numpy.cos(angle) @ weights) * half[:, 0]
        return numpy.vstack([x0 - sa * numpy.r_[0.0, numpy.cumsum(dx)], sa * numpy.r_[0.0, numpy.cumsum(dy)], ca * samples])
    return solve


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
    are within target_error (the error falls with the panels down to rounding)."""
    panels = fewest(lambda n: error_of(fixed_sampled(problem_, n, samples)()) <= target_error, most)
    if panels is None:
        return None, None, None
    solve = fixed_sampled(problem_, panels, samples)
    return panels, solve, error_of(solve())


def fixed_end_seconds(problem_, panels):
    """Seconds of x(L) alone on the same equal panels (centerline.fixed_end_point): what sampling adds."""
    return loop_seconds(lambda: fixed_end_point(problem_.turning_rate, problem_.axis_angle, problem_.initial_radius,
                                                problem_.length, panels))


def dop853_to(problem_, samples, tolerance, error_of, start):
    """DOP853 at the loosest half-decade rtol from `start` down to 1e-13 whose sampled centerline
    meets the tolerance; if none does, the most accurate of them, with met = False (tightening stops
    once the error grows: rounding has taken over)."""
    tried = []
    for rtol in [r for r in RTOLS if r <= start * (1 + 1e-9)]:
        solve = dop853_sampled(problem_, samples, rtol)
        started = timeit.default_timer()
        error = float(error_of(solve()[1:4]))
        tried.append((error, rtol, solve, timeit.default_timer() - started))
        if error <= tolerance or (len(tried) > 1 and error > tried[-2][0]):
            break
    error, rtol, solve, once = min(tried, key=lambda found: found[0])
    return {"rtol": rtol, "solve": solve, "once": once, "error": error, "met": error <= tolerance}


def fewest_script_points(problem_, samples, tolerance, error_of, most=16):
    """(points per gap, the script's call, its error) at the fewest points meeting the tolerance."""
    points = fewest(lambda n: error_of(gauss_legendre_script(problem_, samples, n)()) <= tolerance, most)
    if points is None:
        return None, None, None
    solve = gauss_legendre_script(problem_, samples, points)
    return points, solve, error_of(solve())


RATIOS = [("ratio", "dop853", "new"), ("repeated_ratio", "dop853", "repeated"), ("over_script", "new", "script"),
          ("over_fixed", "new", "fixed"), ("repeated_over_fixed", "repeated", "fixed")]  # (name, slower, faster)


def ratios(rounds, pairs):
    """name -> the median over the rounds of slower / faster, for each (name, slower, faster) whose two loops ran."""
    return {name: round_ratio(rounds, slower, faster) if slower in rounds and faster in rounds else None
            for name, slower, faster in pairs}


def row(name, length, tolerance=None, quad=True, script=True):
    """One scene at one length (and tolerance): a new scene, the repeated call, the best fixed mesh,
    DOP853 and the closed-form script, all asked for the same samples, timed in turns."""
    text = scene_text(name, length, tolerance, samples_for(float(length)))
    scene = rods.loads(text, f"{name}.toml")
    result = rods.compute(scene)
    samples = result.s
    check = check_points(samples.size)
    exact = sampled_reference(scene, samples[check])
    error_of = lambda rows: float(numpy.abs(numpy.asarray(rows)[:, check].T - exact).max())  # rows: (3, samples)
    ours_error = error_of(result["centerline"].T)
    computed = result.summary["computed"]["centerline"]
    rod = problem(scene)
    # the fixed mesh that reaches what the scene vouches for: a true error within our estimate
    panels, fixed, fixed_error = best_fixed(rod, samples, computed["error_estimate"], error_of)
    points, gauss, gauss_error = (fewest_script_points(rod, samples, scene.tolerance, error_of) if script
                                  else (None, None, None))
    theirs = dop853_to(rod, samples, scene.tolerance, error_of, start=min(1e-4, 100 * scene.tolerance * 130.0 / length))
    calls = {"new": new_scene(text), "repeated": lambda: rods.compute(scene), "dop853": theirs["solve"]}
    calls |= ({"fixed": fixed} if fixed else {}) | ({"script": gauss} if gauss else {})
    slow = theirs["once"] > SLOW_SECONDS
    seconds, rounds = side_by_side(calls, repeats=1 if theirs["once"] > 20 * SLOW_SECONDS else 3 if slow else REPEATS,
                                   numbers={"dop853": 1} if slow else None)
    found = ratios(rounds, RATIOS)
    careful = {"epsabs": None, "seconds": None, "error": None}
    if quad and length <= 1e3:  # nested quad costs the square of the panels: only the short rod
        for epsabs in EPSABS:
            solve = nested_quad(rod, epsabs)
            error = float(numpy.abs(numpy.asarray(solve()) - exact[-1]).max())  # x(L) alone
            if error <= scene.tolerance:
                careful = {"epsabs": epsabs, "seconds": loop_seconds(solve, repeats=3), "error": error}
                break
    goal = GOALS.get(float(length)) if scene.tolerance == 1e-10 else None
    return {"scene": name, "length": float(length), "samples": int(samples.size), "tolerance": scene.tolerance,
            "new_seconds": seconds["new"], "repeated_seconds": seconds["repeated"], "ours_error": ours_error,
            "ours_estimate": computed["error_estimate"], "ours_method": computed["method"],
            "fixed_panels": panels, "fixed_seconds": seconds.get("fixed"), "fixed_error": fixed_error,
            "fixed_end_point_seconds": fixed_end_seconds(rod, panels) if panels else None,
            "script_points": points, "script_seconds": seconds.get("script"), "script_error": gauss_error,
            "dop853_seconds": seconds["dop853"], "dop853_error": theirs["error"], "dop853_rtol": theirs["rtol"],
            "dop853_met": theirs["met"], **found, "rounds": rounds,
            "goal": goal, "goal_met": None if goal is None else found["ratio"] >= goal,
            "script_goal": OVER_SCRIPT if gauss and scene.tolerance == 1e-10 else None,
            "script_goal_met": None if not gauss or scene.tolerance != 1e-10 else found["over_script"] <= OVER_SCRIPT,
            "quad_seconds": careful["seconds"], "quad_error": careful["error"], "quad_epsabs": careful["epsabs"]}


def user_path(quick, log=print):
    """fig2c's user path over the lengths (the tolerance of the scene, 1e-10) and at L = 130 over
    the tolerances: (rows in L, rows in tolerance)."""
    in_length = [_logged(row("fig2c", length), log) for length in LENGTHS[quick]]
    in_tolerance = [_logged(row("fig2c", 130.0, tolerance, quad=False), log) for tolerance in TOLERANCES[quick]
                    if tolerance != 1e-10]
    return in_length, in_tolerance


def _logged(found, log):
    ms = lambda v: "-" if v is None else f"{v * 1e3:.3g} ms"
    dop = (f"{ms(found['dop853_seconds'])} at rtol {found['dop853_rtol']:.2g}"
           + ("" if found["dop853_met"] else f" (misses the tolerance: {found['dop853_error']:.2g})"))
    log(f"  fig2c L = {found['length']:g}, tolerance {found['tolerance']:g}, {found['samples']} samples: new scene "
        f"{ms(found['new_seconds'])} (repeated call {ms(found['repeated_seconds'])}; error {found['ours_error']:.2g}, "
        f"estimate {found['ours_estimate']:.2g}); DOP853 {dop}: {found['ratio']:.3g}x"
        + (f"; script ({found['script_points']} points a gap) {ms(found['script_seconds'])}: new / script "
           f"{found['over_script']:.2f}" if found["script_seconds"] else "")
        + (f"; best fixed mesh {ms(found['fixed_seconds'])} ({found['fixed_panels']} panels)" if found["fixed_seconds"] else "")
        + (f"; nested quad {ms(found['quad_seconds'])} at epsabs {found['quad_epsabs']:.0e}" if found["quad_seconds"] else ""))
    return found


def worst_ratio(rows, key="ratio"):
    measured = [r[key] for r in rows if r.get(key) is not None]
    return min(measured) if measured else None


def estimate_factors(rows):
    """estimate / true error of the samples (>= 1 for an honest estimate)."""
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
