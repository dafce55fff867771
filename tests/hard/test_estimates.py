"""The centerline's error estimate is honest and tight: at least the true error, at most 10x it.

The true error is the largest over every 13th sample (and the last) of |x - x_ref|, against
references to 25 digits: closed forms where B is constant or linear, composite Gauss-Legendre in
mpmath otherwise, and, for long rods of a periodic stiffness, the period-by-period formula
(bench.reference.periodic_sampled), checked here against the direct quadrature. The elastica's
own estimate (Richardson on its Runge-Kutta mesh) is measured against Euler's elastica in
tests/simulate/test_elastica.py.
"""
import dataclasses

import mpmath
import numpy
import pytest

import rods
from bench.problems import SCENES, problem
from bench.reference import periodic_sampled, sampled
from simulate.scene.schema import check

TIGHT = 10.0
# every shipped scene whose centerline is a turning-angle integral with a high-precision reference
WITH_REFERENCE = ["fig1", "fig2a", "fig2b", "fig2c", "twisted_helix", "critical_length_sweep", "dna_ring",
                  "twisted_ring", "lancret-nonfree", "lancret-untwisted", "inverse-nucleosome", "inverse-ring-defects",
                  "inverse-helix", "michell", "ring_inhomogeneity_sweep", "soft_spot_depth_sweep",
                  "dna-126bp", "dna-168bp"]
FIG2C_PERIOD = lambda: 50 * mpmath.pi  # B = 1 + 0.1 sin(s / 25 + 2)


def _true_error(result, reference_of):
    every = numpy.unique(numpy.r_[numpy.arange(0, result.s.size, 13), result.s.size - 1])
    exact = numpy.array([[float(v) for v in row] for row in reference_of(result.s[every])])
    return float(numpy.abs(result["centerline"][every] - exact).max())


def _judge(achieved, label, result, reference_of):
    """Honest: true error <= estimate. Tight: estimate <= 10 x the true error, or 10 ulp of the
    largest coordinate where the values are exact to their last bit (no estimate resolves less)."""
    estimate = result.summary["computed"]["centerline"]["error_estimate"]
    error = _true_error(result, reference_of)
    resolution = float(numpy.spacing(numpy.abs(result["centerline"]).max()))
    achieved(f"{label}: true error, at most the estimate {estimate:.2g}", error, estimate)
    achieved(f"{label}: estimate / true error (tight)", estimate / max(error, resolution), TIGHT)
    return estimate, error


@pytest.mark.parametrize("name", WITH_REFERENCE)
def test_every_shipped_scene_estimates_its_centerline_error_honestly_and_tightly(name, achieved):
    scene = rods.load(SCENES / f"{name}.toml")
    result = rods.compute(scene, want=["centerline"])
    _judge(achieved, name, result, lambda s: sampled(problem(scene), s))


def test_the_shipped_scenes_without_a_reference_here_are_the_exact_straight_rods_and_the_elastica():
    covered = set(WITH_REFERENCE) | {"elastica"}  # its test is in tests/simulate/test_elastica.py
    for path in sorted(SCENES.glob("*.toml")):
        if path.stem in covered:
            continue
        scene = rods.load(path)
        result = rods.compute(scene, want=["centerline"])
        if result.summary["verdict"] != "equilibrium":  # nothing computed, nothing estimated
            assert "centerline" not in result.summary["computed"], path.stem
            continue
        assert scene.family == "straight", f"{path.stem} ({scene.family}) has no reference in this file"
        s = result.s
        assert result.summary["computed"]["centerline"]["error_estimate"] == 0.0
        assert numpy.array_equal(result["centerline"], numpy.column_stack([0 * s, 0 * s, s])), path.stem


@pytest.mark.parametrize("length", [1e3, 1e4, 1e5])
def test_a_long_rod_of_periodic_stiffness_is_estimated_honestly_and_tightly(length, achieved):
    scene = dataclasses.replace(rods.load(SCENES / "fig2c.toml"), length=length)
    result = rods.compute(scene, want=["centerline"])
    estimate, _ = _judge(achieved, f"fig2c, L = {length:g}", result,
                         lambda s: periodic_sampled(problem(scene), FIG2C_PERIOD, list(s)))
    assert estimate <= scene.tolerance and result.summary["warnings"] == []  # 1e-10 is met, and said to be


@pytest.mark.parametrize("name", ["fig2a", "fig2b"])
def test_a_long_rod_in_closed_form_is_estimated_honestly_and_tightly(name, achieved):
    scene = dataclasses.replace(rods.load(SCENES / f"{name}.toml"), length=1e5)
    result = rods.compute(scene, want=["centerline"])
    _judge(achieved, f"{name}, L = 1e5", result, lambda s: sampled(problem(scene), s))


def test_the_periodic_reference_agrees_with_the_direct_quadrature():
    scene = dataclasses.replace(rods.load(SCENES / "fig2c.toml"), length=700.0)
    s = [0.0, 100.0, 50 * 3.14159, 500.0, 700.0]
    periodic, direct = periodic_sampled(problem(scene), FIG2C_PERIOD, s), sampled(problem(scene), s)
    assert max(abs(a - b) for p, d in zip(periodic, direct) for a, b in zip(p, d)) < 1e-30


def test_a_float64_running_angle_would_be_caught_on_a_long_rod(monkeypatch, achieved):
    """Without the reduction modulo 2 pi the long rod's error grows (tenfold to a hundredfold, by how the
    machine's sine and cosine round); the estimate, measured rather than modelled, follows it: it stays an
    honest and tight bound of the unreduced run's true error, against the 25-digit reference, on any machine."""
    from simulate.solvers import spectral

    scene = dataclasses.replace(rods.load(SCENES / "fig2c.toml"), length=1e5, want=("centerline",))
    reduced = rods.compute(scene).summary["computed"]["centerline"]["error_estimate"]
    plain = spectral.integrate
    monkeypatch.setattr(spectral, "integrate", lambda *a, angle=False, **k: plain(*a, **k))
    monkeypatch.setattr("simulate.solvers.centerline.integrate", spectral.integrate)
    fresh = dataclasses.replace(scene)
    result = rods.compute(fresh)
    unreduced, error = _judge(achieved, "fig2c, L = 1e5, angle not reduced", result,
                              lambda s: periodic_sampled(problem(scene), FIG2C_PERIOD, list(s)))
    assert unreduced > reduced  # the estimate rises with the error it bounds


@pytest.mark.parametrize("panels", [2, 4, 8])
def test_the_measured_error_of_a_mesh_too_coarse_is_still_an_upper_bound(panels):
    """Between the samples an interpolant errs most; the measurement looks at every point of the mesh."""
    from simulate.solvers.centerline import extended_error, on_mesh
    from simulate.solvers.spectral import at_samples, mesh

    scene = rods.load(SCENES / "inverse-nucleosome.toml")  # k_F = 0.3 + 0.1 cos(2 pi s / 10.5) on [0, 63]
    target, length = scene.settings["target"], scene.length
    x0 = 1 / float(target(numpy.array([0.0]))[0])
    every = numpy.linspace(0.0, length, 1261)[::13]
    exact = numpy.array([[float(v) for v in row] for row in sampled(problem(scene), every)])
    grid = mesh(numpy.linspace(0.0, length, panels + 1), every)
    ours = at_samples(grid, *on_mesh(grid, target, numpy.pi / 2, x0))[1:]
    error = float(numpy.abs(ours - exact[:, :2].T).max())
    measured = extended_error(grid, target, numpy.pi / 2, x0, numpy.array([0.0, length]))  # only the ends asked for
    assert error <= measured <= TIGHT * error


@pytest.mark.parametrize("panels", [2, 4, 8])
def test_the_measured_error_on_samples_that_share_one_map_is_an_upper_bound(panels):
    """Samples that lie alike in every panel are measured by shared maps (the extended x moved from
    the maps' points to the samples, and taken at the panels' exact quarters, where the float64 x is
    evaluated): the measurement still bounds the true error at every sample, tightly."""
    from simulate.solvers.centerline import extended_error, on_mesh
    from simulate.solvers.spectral import aligned, at_samples, mesh

    scene = rods.load(SCENES / "inverse-nucleosome.toml")
    target, length = scene.settings["target"], scene.length
    x0 = 1 / float(target(numpy.array([0.0]))[0])
    samples = numpy.linspace(0.0, length, 8 * panels + 1)  # the quarters among them
    grid = mesh(numpy.linspace(0.0, length, panels + 1), samples)
    assert aligned(grid.edges, samples) == 8 and grid.layout is not None
    exact = numpy.array([[float(v) for v in row] for row in sampled(problem(scene), samples)])
    ours = at_samples(grid, *on_mesh(grid, target, numpy.pi / 2, x0))[1:]
    error = float(numpy.abs(ours - exact[:, :2].T).max())
    measured = extended_error(grid, target, numpy.pi / 2, x0, samples)
    assert error <= measured <= TIGHT * error


def test_the_estimate_adds_the_conditioning_floor_and_the_rounding_of_z_to_what_is_measured():
    """The inputs' own rounding (the floor: theta' by a unit roundoff, alpha, x0) is what no float64
    computation, and no measurement against one in extended precision, can see: the estimate adds it."""
    from simulate.solvers.centerline import axial_rounding, conditioning_floor, with_floor
    from simulate.solvers.spectral import mesh

    scene = rods.load(SCENES / "fig2c.toml")
    result = rods.compute(scene, want=["centerline"])
    computed = result.summary["computed"]["centerline"]
    grid = mesh(numpy.linspace(0.0, scene.length, 3), result.s)
    rate = lambda s: 0.2 + 0.01 * numpy.sin(s)
    alpha = result.summary["axis_angle"]
    floor = conditioning_floor(grid, rate, alpha, 4.0)
    assert floor > 0 and computed["conditioning_floor"] > 0
    estimate, kept = with_floor(1e-13, grid, rate, alpha, 4.0, result.s)
    assert kept == floor and estimate == 1e-13 + floor + axial_rounding(alpha, result.s)
    assert computed["error_estimate"] >= computed["conditioning_floor"]


@pytest.mark.parametrize("curvature", [1e-6, 1e-3])
def test_a_nearly_straight_helix_counts_the_rounding_of_its_axial_coordinate(curvature, achieved):
    """As k_F(0) -> 0 the helix tends to its axis and x, y to their closed forms: what is left is
    z = cos(alpha) s, rounded, which the estimate must cover (and stay tight about)."""
    scene = rods.load(SCENES / "fig2c.toml")
    scene = dataclasses.replace(scene, want=("centerline",), settings={**scene.settings, "initial_curvature": curvature})
    result = rods.compute(scene)
    _judge(achieved, f"fig2c, k_F(0) = {curvature:g}", result, lambda s: sampled(problem(scene), s))
    alpha = result.summary["axis_angle"]
    with mpmath.workdps(30):
        exact = [mpmath.cos(mpmath.mpf(alpha)) * mpmath.mpf(s) for s in result.s[::13]]
    z_error = max(abs(float(mpmath.mpf(z) - e)) for z, e in zip(result["centerline"][::13, 2], exact))
    achieved(f"k_F(0) = {curvature:g}: error of z, at most the estimate", z_error,
             result.summary["computed"]["centerline"]["error_estimate"])


@pytest.mark.parametrize("width", [0.1, 0.02])
def test_a_narrow_stiff_bump_is_resolved_and_estimated_honestly(width, achieved):
    """B = 1 + 0.5 exp(-((s - 65)/w)^2): theta' drops by a third over a width w; the features
    seed the mesh there as at a dip. The reference sees the bump through the samples around it."""
    scene = rods.load(SCENES / "fig2c.toml")
    scene = check(dataclasses.replace(scene, want=("centerline",), bending=f"1 + 0.5*exp(-((s - 65)/{width!r})**2)"))
    result = rods.compute(scene)
    assert result.summary["warnings"] == []
    estimate = result.summary["computed"]["centerline"]["error_estimate"]
    assert estimate <= scene.tolerance
    near = numpy.flatnonzero((result.s > 64.0) & (result.s < 66.0))
    every = numpy.r_[near[::2], result.s.size - 1]
    exact = numpy.array([[float(v) for v in row] for row in sampled(problem(scene), result.s[every])])
    error = float(numpy.abs(result["centerline"][every] - exact).max())
    achieved(f"bump of width {width:g}: true error, at most the estimate {estimate:.2g}", error, estimate)
    achieved(f"bump of width {width:g}: estimate / true error (tight)", estimate / error, TIGHT)
