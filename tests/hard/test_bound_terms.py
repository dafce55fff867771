"""Each term of the centerline's error bound where it dominates (issue 32), and the mesh it decides.

The conditioning floor (centerline.conditioning_floor) is what the float64 centerline moves when its
inputs move by their rounding: x0 by one ulp, theta' by a unit roundoff. Each is measured here by
moving that input alone and integrating again (theta' in extended precision, where the move is
resolved), on a scene where that term is most of the floor; the floor must hold the move and not
exceed it FACTOR-fold. The decided mesh is compared with the fewest equal panels whose true error,
against the 25-digit reference, meets the tolerance.
"""
import dataclasses
import re

import numpy
import pytest

import rods
from bench.problems import SCENES, problem
from bench.reference import periodic_sampled
from simulate.compute import prepare
from simulate.solvers.centerline import PLANAR, conditioning_floor, on_mesh
from simulate.solvers.spectral import EPS, antiderivative_at, at_samples, bare_mesh, mesh
from tests.hard.test_estimates import FIG2C_PERIOD

FACTOR = 1e3  # a term may exceed what it bounds at most this much (a term 1e6 too loose fails)
MESH_FACTOR = 4  # the decided mesh has at most this many times the fewest equal panels that meet the tolerance


def _fig1(moment_constant):
    """fig1 (planar, B = 1 + 0.4 sin(2 pi s / 10), L = 30) with k_F(0) = c: x0 = 1 / c."""
    text = (SCENES / "fig1.toml").read_text().replace("moment_constant = 0.15", f"moment_constant = {moment_constant}")
    scene, prepared = prepare(rods.loads(text, "fig1.toml"), ("centerline",))
    return scene, prepared.fields, prepared.samples


def _x(grid, rate, x0):
    return at_samples(grid, *on_mesh(grid, rate, PLANAR, x0))[1:]


def test_the_floor_holds_x0_moved_by_one_ulp_where_x0_is_most_of_it(achieved):
    """k_F(0) = 1e-4: x0 = 1e4 on a rod of length 30, which barely turns: x0's ulp is the floor."""
    scene, fields, samples = _fig1("1e-4")
    rate, x0 = fields.turning_rate, fields.initial_radius
    grid = mesh(numpy.linspace(0.0, scene.length, 5), samples)
    moved = float(numpy.abs(_x(grid, rate, numpy.nextafter(x0, numpy.inf)) - _x(grid, rate, x0)).max())
    floor = conditioning_floor(grid, rate, PLANAR, x0)
    assert moved >= numpy.spacing(x0) / 2
    achieved("k_F(0) = 1e-4: x moved by x0's ulp, at most the floor", moved, floor)
    achieved("k_F(0) = 1e-4: floor / the move (tight)", floor / moved, FACTOR)


def test_the_floor_holds_the_rate_moved_by_a_unit_roundoff_where_the_rate_is_most_of_it(achieved):
    """fig1 itself (x0 = 6.7): theta' (1 + eps / 2), integrated in extended precision against theta'."""
    scene, fields, _ = _fig1("0.15")
    rate, x0 = fields.turning_rate, fields.initial_radius
    edges = numpy.linspace(0.0, scene.length, 9)
    fine = bare_mesh(edges, dtype=numpy.longdouble)
    at = numpy.linspace(0.0, scene.length, 61).astype(numpy.longdouble)
    scaled = lambda s: rate(s) * (1 + numpy.longdouble(EPS) / 2)
    x = [antiderivative_at(fine, *(part[1:] for part in on_mesh(fine, f, PLANAR, x0)), at) for f in (rate, scaled)]
    assert x[0].dtype == numpy.longdouble
    moved = float(numpy.abs(x[1] - x[0]).max())
    floor = conditioning_floor(bare_mesh(edges), rate, PLANAR, x0)
    assert EPS * abs(x0) < floor / 2  # the rate's term is most of this floor
    achieved("fig1: x moved by theta' (1 + eps/2), at most the floor", moved, floor)
    achieved("fig1: floor / the move (tight)", floor / moved, FACTOR)


def _true_error_on_equal_panels(scene, fields, panels, at, exact):
    grid = mesh(numpy.linspace(0.0, scene.length, panels + 1), at)
    ours = at_samples(grid, *on_mesh(grid, fields.turning_rate, fields.axis_angle, fields.initial_radius))[1:]
    return float(numpy.abs(ours - exact[:, :2].T).max())


@pytest.mark.parametrize("length", [1000.0, 3000.0])
def test_the_decided_mesh_is_within_a_factor_of_the_fewest_equal_panels_that_meet_the_tolerance(length, achieved):
    """fig2c, tolerance 1e-6: the fewest equal panels whose float64 x is within the tolerance of the
    25-digit reference (at 41 points, the ends among them), and the count the equal mesh decides."""
    base = dataclasses.replace(rods.load(SCENES / "fig2c.toml"), length=length, tolerance=1e-6, want=("centerline",))
    result = rods.compute(base)
    decided = int(re.search(r"on (\d+) panels", result.summary["computed"]["centerline"]["method"]).group(1))
    scene, prepared = prepare(base)
    at = numpy.linspace(0.0, length, 41)
    exact = numpy.array([[float(v) for v in row] for row in periodic_sampled(problem(scene), FIG2C_PERIOD, list(at))])
    fewest = next(p for p in range(1, decided + 1)
                  if _true_error_on_equal_panels(scene, prepared.fields, p, at, exact) <= scene.tolerance)
    assert fewest <= decided
    achieved(f"fig2c, L = {length:g}: {decided} panels decided / {fewest} fewest", decided / fewest, MESH_FACTOR)
