"""The critical length of fig2b: `rods.compute(scene, want=["stability"])` against the brute force.

The brute force is what a user without the Jacobi equations writes: SciPy's DOP853 on the
nonlinear statics (directors R, position x, force F, moment M; 18 unknowns) from the clamped
end, F(0) and M(0) pushed by +-eps in each of six directions, the 6 x 6 shooting Jacobian
d(x, rotation)/d(F(0), M(0)) by central differences of the dense outputs, the first sign change
of its determinant bracketed on a grid of four points per unit length and refined by brentq.
Its rtol runs over decades with eps = rtol^(1/3), the best step for central differences.

Ours is the user path, rods.compute at the test's target of 1e-10 relative; its first mesh
(h ||A|| = 1/2 with sixth-order steps) already lands at rounding level, so looser targets would
cost the same. Reference: the same search on a four times finer first mesh. The brute force is
timed once per rtol (it takes seconds); ours as a loop median.
The baseline a careful user writes instead (the goal: a new scene at least 10x faster): the Jacobi
system by hand, the statics linearised in the fixed frame about the equilibrium integrated beside it
(w' = G (dM + M x w), dx' = w x d3, dF' = 0, dM' = dF x d3 + F x (w x d3), G = R K^-1 R^T,
K = diag(B, B, C)), the six clamped solutions (w, dx) = 0, (dF, dM) = unit vectors at s = 0,
90 unknowns in all, by DOP853, up to a terminal event at the first zero of det(w, dx) (from s = 1
on: s = 0 is the clamped end's zero), at the loosest rtol (half decades) whose root is within
1e-10 relative of the reference. Ours, as a new scene (a new text each call) and as a repeated
call, and the hand-written system are timed in turns (bench.user_path.side_by_side).
"""
import math
import re
import time

import numpy

import rods
from simulate.solvers import stability
from simulate.compute import validate

from .problems import SCENES
from .user_path import RTOLS as HALF_DECADES
from .user_path import loop_seconds, new_scene, round_ratio, side_by_side

RTOLS = (1e-6, 1e-8, 1e-10, 1e-12)
GOAL_SECONDS = 0.02
GOAL_OVER_JACOBI = 10.0  # the hand-written Jacobi system on DOP853 / a new scene, at least
RELATIVE = 1e-10


def _hat(v):
    return numpy.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _vee(m):
    return numpy.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / 2


def brute_force(scene, rtol):
    """A callable returning the first sign change in (1, L] of the shooting determinant."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    base = _start(scene)
    B, C, length = scene.bending, scene.twisting, scene.length

    def rhs(s, y):
        R, force, moment = y[:9].reshape(3, 3), y[12:15], y[15:18]
        b, c = float(B(numpy.array([s]))[0]), float(C(numpy.array([s]))[0])
        strains = R.T @ moment / numpy.array([b, b, c])
        return numpy.concatenate([(R @ _hat(strains)).ravel(), R[:, 2], numpy.zeros(3), numpy.cross(force, R[:, 2])])

    eps = rtol ** (1 / 3)

    def solve():
        dense = []
        for j in range(6):
            for sign in (1.0, -1.0):
                y0 = base.copy()
                y0[12 + j] += sign * eps
                dense.append(solve_ivp(rhs, (0.0, length), y0, method="DOP853", rtol=rtol, atol=rtol, dense_output=True).sol)

        def determinant(s):
            columns = []
            for j in range(6):
                plus, minus = dense[2 * j](s), dense[2 * j + 1](s)
                turn = _vee(plus[:9].reshape(3, 3) @ minus[:9].reshape(3, 3).T)
                columns.append(numpy.concatenate([plus[9:12] - minus[9:12], turn]) / (2 * eps))
            return numpy.linalg.det(numpy.array(columns).T)

        grid = numpy.linspace(1.0, length, int(4 * length))
        values = [determinant(s) for s in grid]
        for k in range(1, grid.size):
            if numpy.sign(values[k]) != numpy.sign(values[k - 1]):
                return brentq(determinant, grid[k - 1], grid[k], xtol=1e-14, rtol=1e-15)
        return None
    return solve


def _start(scene):
    """(directors R, position, force, moment) at the clamped end, from the equilibrium rods.compute found."""
    start = rods.compute(scene, want=["material-frame", "centerline", "force", "moment"])
    directors = start["material-frame"][0].reshape(3, 3).T  # columns d1, d2, d3
    force0 = numpy.zeros(3)  # fig2b is free standing (F2_on_helix)
    return numpy.concatenate([directors.ravel(), start["centerline"][0], force0, start["moment"][0]])


def hand_jacobi(scene, rtol):
    """A callable returning the first conjugate point in (1, L] of the hand-written Jacobi system on DOP853."""
    from scipy.integrate import solve_ivp

    base = _start(scene)
    B, C, length = scene.bending, scene.twisting, scene.length
    columns = numpy.zeros((12, 6))
    columns[6:, :] = numpy.eye(6)  # (w, dx) = 0, (dF, dM) = unit vectors: clamped at s = 0
    y0 = numpy.concatenate([base, columns.ravel()])

    def rhs(s, y):
        R, force, moment = y[:9].reshape(3, 3), y[12:15], y[15:18]
        b, c = float(B(numpy.array([s]))[0]), float(C(numpy.array([s]))[0])
        compliance = R @ numpy.diag([1 / b, 1 / b, 1 / c]) @ R.T  # G = R K^-1 R^T
        tangent = R[:, 2]
        statics = numpy.concatenate([(R @ _hat(R.T @ moment / numpy.array([b, b, c]))).ravel(), tangent, numpy.zeros(3),
                                     numpy.cross(force, tangent)])
        Y = y[18:].reshape(12, 6)
        w, dF, dM = Y[0:3], Y[6:9], Y[9:12]
        turned = numpy.cross(w.T, tangent).T  # w x d3, each column
        jacobi = numpy.vstack([compliance @ (dM + numpy.cross(moment, w.T).T), turned, numpy.zeros((3, 6)),
                               numpy.cross(dF.T, tangent).T + numpy.cross(force, turned.T).T])
        return numpy.concatenate([statics, jacobi.ravel()])

    determinant = lambda s, y: numpy.linalg.det(y[18:].reshape(12, 6)[:6])
    determinant.terminal = True

    def solve():
        first = solve_ivp(rhs, (0.0, 1.0), y0, method="DOP853", rtol=rtol, atol=rtol)
        rest = solve_ivp(rhs, (1.0, length), first.y[:, -1], method="DOP853", rtol=rtol, atol=rtol, events=determinant)
        return float(rest.t_events[0][0]) if rest.t_events[0].size else None
    return solve


def jacobi_to(scene, reference, relative=RELATIVE, start=1e-8):
    """The hand-written Jacobi system at the loosest half-decade rtol from `start` whose root is within
    `relative` of the reference (else its most accurate run, met = False)."""
    tried = []
    for rtol in [r for r in HALF_DECADES if r <= start * (1 + 1e-9)]:
        solve = hand_jacobi(scene, rtol)
        value, seconds = _once(solve)
        error = abs(value - reference) if value is not None else math.inf
        tried.append({"rtol": rtol, "solve": solve, "once": seconds, "critical_length": value, "error": error})
        if error <= relative * reference:
            break
    best = min(tried, key=lambda r: r["error"])
    return best | {"met": best["error"] <= relative * reference}


def new_scene_row(reference, quick):
    """A new fig2b scene (stability only) against the hand-written Jacobi system at 1e-10, in turns."""
    text = (SCENES / "fig2b.toml").read_text()
    text, count = re.subn(r"(?m)^want = \[.*\]$", 'want = ["stability"]', text)
    if count != 1:
        raise ValueError("fig2b.toml has no single `want = [...]` line to replace")
    scene = rods.loads(text, "fig2b.toml")
    summary = rods.compute(scene).summary
    theirs = jacobi_to(scene, reference)
    calls = {"new": new_scene(text), "repeated": lambda: rods.compute(scene), "jacobi": theirs["solve"]}
    seconds, rounds = side_by_side(calls, repeats=3 if quick else 5)
    ratio = round_ratio(rounds, "jacobi", "new")
    return {"new_seconds": seconds["new"], "repeated_seconds": seconds["repeated"], "jacobi_seconds": seconds["jacobi"],
            "jacobi_rtol": theirs["rtol"], "jacobi_critical_length": theirs["critical_length"],
            "jacobi_error": theirs["error"], "jacobi_met": theirs["met"],
            "ours_critical_length": summary["critical_length"], "ours_error": abs(summary["critical_length"] - reference),
            "ours_estimate": summary["critical_length_error"], "ratio": ratio,
            "repeated_ratio": round_ratio(rounds, "jacobi", "repeated"), "goal": GOAL_OVER_JACOBI,
            "goal_met": ratio >= GOAL_OVER_JACOBI and abs(summary["critical_length"] - reference) <= RELATIVE * reference,
            "rounds": rounds}


def _once(call):
    started = time.perf_counter()
    value = call()
    return value, time.perf_counter() - started


def rows(quick):
    """(reference, rows): the user path at its 1e-10 target, then the brute force at each rtol."""
    scene = rods.load(SCENES / "fig2b.toml")
    matrix = stability.jacobi_matrix(scene, validate(scene)[1])
    reference = stability.critical_length(matrix, scene.length, refinement=4).critical_length
    call = lambda: rods.compute(scene, want=["stability"]).summary
    summary = call()
    found = [{"method": "rods.compute", "setting": stability.RELATIVE_TARGET, "seconds": loop_seconds(call, repeats=3),
              "critical_length": summary["critical_length"], "estimate": summary["critical_length_error"],
              "error": abs(summary["critical_length"] - reference)}]
    for rtol in (RTOLS[-2:-1] if quick else RTOLS):
        value, seconds = _once(brute_force(scene, rtol))
        found.append({"method": "DOP853 shooting (finite differences)", "setting": rtol, "seconds": seconds,
                      "critical_length": value, "estimate": None, "error": abs(value - reference) if value else None})
    return reference, found


def goal(found):
    """Ours at 1e-10 (the user path) against the goal, and beside the brute force's most accurate run."""
    mine = next(r for r in found if r["method"] == "rods.compute")
    theirs = [r for r in found if r["method"].startswith("DOP853") and r["error"] is not None]
    best = min(theirs, key=lambda r: r["error"]) if theirs else None
    return {"ours_seconds": mine["seconds"], "ours_relative_error": mine["error"] / mine["critical_length"],
            "ours_relative_estimate": mine["estimate"] / mine["critical_length"], "goal_seconds": GOAL_SECONDS,
            "goal_met": mine["seconds"] <= GOAL_SECONDS and mine["error"] <= 1e-10 * mine["critical_length"],
            "brute_force_best_relative_error": best["error"] / best["critical_length"] if best else None,
            "brute_force_best_seconds": best["seconds"] if best else None,
            "ratio": best["seconds"] / mine["seconds"] if best else None}
