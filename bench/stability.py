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
"""
import time

import numpy

import rods
from simulate.solvers import stability
from simulate.compute import validate

from .problems import SCENES
from .user_path import loop_seconds

RTOLS = (1e-6, 1e-8, 1e-10, 1e-12)
GOAL_SECONDS = 0.02


def _hat(v):
    return numpy.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _vee(m):
    return numpy.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / 2


def brute_force(scene, rtol):
    """A callable returning the first sign change in (1, L] of the shooting determinant."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    start = rods.compute(scene, want=["material-frame", "centerline", "force", "moment"])
    directors = start["material-frame"][0].reshape(3, 3).T  # columns d1, d2, d3
    force0 = numpy.zeros(3)  # fig2b is free standing (F2_on_helix)
    base = numpy.concatenate([directors.ravel(), start["centerline"][0], force0, start["moment"][0]])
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
    for rtol in (RTOLS[-2:] if quick else RTOLS):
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
