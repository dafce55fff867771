"""The spectral antiderivative, the stiffness-dip finder and their error reports."""
import numpy
import pytest
from hypothesis import given, settings

from simulate.scene.expressions import Profile, parse
from simulate.scene.features import breakpoints, dips
from simulate.solvers.spectral import antiderivative, fixed
from tests.strategies import narrow_gaussians


def _profile(text):
    return Profile(parse(text, {}, "test"), text, "test")


def test_a_fixed_mesh_integrates_a_polynomial_of_lower_degree_exactly():
    poly = numpy.polynomial.Polynomial([1.0, -2.0, 0.5, 0.25])
    result = fixed(lambda s: poly(s)[None, :], 3.0, panels=2, degree=8)
    exact = poly.integ()
    points = numpy.linspace(0, 3, 7)
    assert numpy.max(numpy.abs(result(points)[0] - (exact(points) - exact(0)))) < 1e-14
    assert result.error < 1e-12


def test_the_adaptive_antiderivative_meets_its_tolerance_and_reports_it():
    result = antiderivative(lambda s: numpy.cos(3 * s)[None, :], 20.0, 1e-12)
    assert result.converged and result.note == "" and result.error <= 1e-12
    assert abs(result.end[0] - numpy.sin(60.0) / 3) < 1e-13


def test_a_budget_too_small_is_reported_not_hidden():
    result = antiderivative(lambda s: numpy.cos(40 * s)[None, :], 100.0, 1e-12, max_nodes=256)
    assert not result.converged and result.exhausted and "node budget 256" in result.note


def test_noise_in_the_integrand_stops_refinement_instead_of_exhausting_the_budget():
    rng = numpy.random.default_rng(0)
    noisy = lambda s: (numpy.exp(-s) * (1 + 1e-13 * rng.standard_normal(s.shape)))[None, :]
    result = antiderivative(noisy, 10.0, 1e-16)
    assert not result.exhausted and result.evaluations < 10 ** 5
    assert abs(result.end[0] - (1 - numpy.exp(-10.0))) < 1e-11


def test_a_non_finite_integrand_names_the_point():
    with pytest.raises(FloatingPointError, match="not finite at s = "), numpy.errstate(divide="ignore"):
        antiderivative(lambda s: (1 / (s - 2.0))[None, :], 4.0, 1e-8, panel_length=0.5)


def test_a_narrow_dip_is_found_with_its_width_and_graded_breakpoints():
    profile = _profile("1e-6 + (1 - 1e-6)*tanh((s - 3)/0.01)**2")
    (where, width), = dips(profile, 10.0)
    assert where == pytest.approx(3.0, abs=1e-12)
    assert width == pytest.approx(numpy.sqrt(2e-6 / (2 * (1 - 1e-6) / 1e-4)), rel=1e-6)
    edges = numpy.array(breakpoints(profile, 10.0))
    graded = [where] + [where + sign * width * 2.0 ** k for k in range(20) for sign in (-1, 1)
                        if width * 2.0 ** k < 8.0 and 0 < where + sign * width * 2.0 ** k < 10.0]
    assert numpy.all(numpy.isin(graded, edges))  # x, x +- w, x +- 2w, ... up to the coarsest panel
    near = numpy.sort(numpy.abs(edges - 3.0))
    assert near[0] == 0 and near[1] < width  # the enclosures' pieces grade finer still, where B ~ 1e-6 doubles


def test_a_gentle_profile_has_no_dip_to_seed():
    assert dips(_profile("1 + 0.1*sin(0.04*s + 2)"), 130.0) == []


def test_the_end_point_alone_is_the_fixed_mesh_centerline_at_l():
    from bench.problems import shipped
    from simulate.solvers.centerline import canonical_tangent, fixed_end_point

    rod = shipped("fig2c")
    for panels in (2, 100):
        theta = fixed(lambda s: rod.turning_rate(s)[None, :], rod.length, panels)
        whole = fixed(lambda s: canonical_tangent(theta(s)[0], rod.axis_angle), rod.length, panels,
                      start=(rod.initial_radius, 0.0, 0.0)).end
        alone, evaluations = fixed_end_point(rod.turning_rate, rod.axis_angle, rod.initial_radius, rod.length, panels)
        assert numpy.max(numpy.abs(whole - alone)) < 1e-12 and evaluations == 32 * panels


def test_evaluation_in_chunks_matches_evaluation_point_by_point_block():
    from simulate.solvers.spectral import CHUNK

    result = antiderivative(lambda s: numpy.vstack([numpy.cos(s), numpy.sin(s)]), 50.0, 1e-12)
    points = numpy.linspace(0, 50, 2 * CHUNK + 17).reshape(-1, 1)
    together = result(points)
    assert together.shape == (2, points.shape[0], 1)
    assert numpy.max(numpy.abs(together[:, -17:, 0] - result(points[-17:, 0]))) < 1e-15
    assert numpy.max(numpy.abs(together[0, :, 0] - numpy.sin(points[:, 0]))) < 1e-12


def test_a_closed_planar_scene_whose_compliance_cannot_be_resolved_is_refused(tmp_path):
    from simulate.scene.errors import SceneError
    from simulate.families import fields
    from simulate.scene.schema import load
    from tests.simulate.scenes import variant

    scene = load(variant(tmp_path, "dna_ring", "dna_ring_budget", {("output", "max_nodes"): 64,
                                                                   ("rod", "bending"): "1 + 0.5*sin(40*s)"}))
    with pytest.raises(SceneError, match=r"\[solution\] closed.*node budget 64"):
        fields(scene)


def test_a_mesh_for_many_samples_keeps_no_per_sample_maps_and_samples_alike():
    from simulate.solvers.spectral import MESH_SAMPLES, at_samples, integrate, mesh

    edges, many = numpy.linspace(0.0, 50.0, 8), numpy.linspace(0.0, 50.0, MESH_SAMPLES + 3)
    big, small = mesh(edges, many), mesh(edges, many[::7])
    assert big.weights is None and big.blocks is None and small.weights is not None
    values = numpy.cos(big.points).reshape(1, 7, -1)
    _, offsets, _ = integrate(big, values, (0.0,), points=False)
    found = at_samples(big, values, offsets)[0]
    assert found.shape == many.shape
    assert numpy.max(numpy.abs(found - numpy.sin(many))) < 1e-13
    assert numpy.max(numpy.abs(found[::7] - at_samples(small, values, offsets)[0])) < 1e-14


@pytest.mark.parametrize("dtype", [float, numpy.longdouble])
@pytest.mark.parametrize("panels", [1, 3])
def test_a_mesh_of_few_panels_integrates_by_its_dense_map_as_by_panel_sums(panels, dtype):
    import dataclasses

    from simulate.solvers.spectral import DENSE_PANELS, TWO_PI, _at_points_and_end, _dense, integrate, mesh

    edges = numpy.r_[0.0, numpy.cumsum(numpy.linspace(1.0, 2.0, panels))] * 7.0
    grid = mesh(edges, numpy.linspace(0.0, edges[-1], 11), dtype=dtype)
    assert panels <= DENSE_PANELS and (grid.dense is not None) == (numpy.dtype(dtype) == numpy.float64)  # BLAS only
    if grid.dense is None:  # the dense path is still right in extended precision, where it is not chosen
        grid = dataclasses.replace(grid, dense=_dense(grid.half, _at_points_and_end(grid.degree, numpy.dtype(dtype))))
    summed = dataclasses.replace(grid, dense=None)
    values = numpy.stack([5 * numpy.cos(grid.points), numpy.exp(grid.points / 20)]).reshape(2, panels, -1)
    for angle in (False, True):
        dense, by_panels = integrate(grid, values, (0.5, -3.0), angle=angle), integrate(summed, values, (0.5, -3.0), angle=angle)
        for found, expected in zip(dense, by_panels):
            assert found.dtype == expected.dtype == numpy.dtype(dtype)
            difference = found - expected
            if angle and found is dense[0]:  # the angle is reduced, by either path, to the same angle modulo 2 pi
                turn = TWO_PI[numpy.dtype(dtype)]
                difference = numpy.remainder(difference + turn / 2, turn) - turn / 2
            assert numpy.max(numpy.abs(difference)) < 1e3 * numpy.finfo(dtype).eps
    # the antiderivative itself: 5 sin(s) + 0.5 and 20 (exp(s / 20) - 1) - 3 at the points
    at_points, _, end = integrate(grid, values, (0.5, -3.0))
    exact = numpy.stack([5 * numpy.sin(grid.points) + 0.5, 20 * numpy.expm1(grid.points / 20) - 3.0]).reshape(2, panels, -1)
    assert numpy.max(numpy.abs(at_points - exact)) < 1e-11
    assert numpy.max(numpy.abs(end - exact[:, -1, -1] - [5 * numpy.sin(edges[-1]) - 5 * numpy.sin(grid.points[-1]),
                                                        20 * (numpy.exp(edges[-1] / 20) - numpy.exp(grid.points[-1] / 20))])) < 1e-11


@pytest.mark.parametrize("dtype", [float, numpy.longdouble])
def test_evaluating_by_coefficients_agrees_with_the_sample_maps_and_the_antiderivative(dtype):
    from simulate.solvers.spectral import antiderivative_at, at_samples, integrate, mesh

    edges, points = numpy.array([0.0, 3.0, 4.5, 9.0, 12.0, 20.0, 26.0]), numpy.linspace(0.0, 26.0, 301)
    grid = mesh(edges, points, dtype=dtype)
    values = numpy.stack([numpy.cos(grid.points), 3 * grid.points ** 2]).reshape(2, edges.size - 1, -1)
    _, offsets, _ = integrate(grid, values, (1.0, 0.0), points=False)
    found = antiderivative_at(grid, values, offsets, points)
    assert found.dtype == numpy.dtype(dtype)
    assert numpy.max(numpy.abs(found - at_samples(grid, values, offsets))) < 1e3 * numpy.finfo(dtype).eps * 26.0 ** 3
    exact = numpy.stack([numpy.sin(points.astype(dtype)) + 1, points.astype(dtype) ** 3])
    assert numpy.max(numpy.abs(found[0] - exact[0])) < 1e-13
    assert numpy.max(numpy.abs(found[1] - exact[1]) / 26.0 ** 3) < 1e-14


def test_evaluating_by_coefficients_takes_many_points_a_chunk_at_a_time_and_any_shape():
    from simulate.solvers.spectral import CHUNK, antiderivative_at, integrate, mesh

    grid = mesh(numpy.linspace(0.0, 30.0, 6), ())
    values = numpy.cos(grid.points).reshape(1, 5, -1)
    _, offsets, _ = integrate(grid, values, (0.0,), points=False)
    many = numpy.linspace(0.0, 30.0, CHUNK + 5)[::-1]  # more than a chunk, and not sorted
    assert numpy.max(numpy.abs(antiderivative_at(grid, values, offsets, many)[0] - numpy.sin(many))) < 1e-13
    square = many[:12].reshape(3, 4)
    assert antiderivative_at(grid, values, offsets, square).shape == (1, 12)


def _integrand_tail(integrand, lo, hi):
    """max over components of the last three Chebyshev coefficients of the integrand on [lo, hi], times the width."""
    from simulate.solvers.spectral import DEGREE, TAIL, _coefficients

    coefficients = _coefficients(integrand, numpy.array([lo]), numpy.array([hi]), DEGREE)
    return float(numpy.abs(coefficients[:, 0, -TAIL:]).max()) * (hi - lo)


def test_panel_tails_add_up_linearly_and_the_noisy_ones_in_quadrature():
    from simulate.solvers.spectral import EPS, _assemble

    lo, hi = numpy.array([0.0, 1.0, 3.0, 4.0]), numpy.array([1.0, 3.0, 4.0, 6.0])
    coefficients = numpy.zeros((1, 4, 32))
    coefficients[0, :, 0] = [1.0, 0.5, 2.0, 1.0]  # constant integrands: increments 1, 1, 2, 2
    tails, noisy = numpy.array([1e-9, 2e-9, 3e-12, 4e-12]), numpy.array([False, False, True, True])
    found = _assemble(coefficients, lo, hi, tails, noisy, None, 128, True)
    running = numpy.abs(numpy.cumsum([1.0, 1.0, 2.0, 2.0])).max()
    assert found.truncation == pytest.approx(3e-9 + 5e-12 + 2 * EPS * running, rel=1e-12)
    assert found.rounding == pytest.approx(2 * EPS * running, rel=1e-12)
    assert found.end[0] == pytest.approx(6.0, rel=1e-15)


def test_the_tolerance_is_shared_over_the_panels_in_proportion_to_their_width():
    """Every panel kept meets its share tolerance x width / L, and every panel it was cut from did not:
    the refinement stops where, and only where, the share is met."""
    integrand = lambda s: (numpy.cos(3 * s) / (1 + 0.5 * numpy.sin(s)))[None, :]
    length = 20.0
    start = numpy.linspace(0.0, length, 4)  # ceil(20 / 8) = 3 first panels, each a third of the rod
    first = start[1] - start[0]
    # the first panel's tail between its share (a third of the tolerance) and the square root of a third
    # of it: a share in proportion to the width cuts it, a share growing slower than the width would not
    tolerance = _integrand_tail(integrand, 0.0, first) / 0.45
    result = antiderivative(integrand, length, tolerance, panel_length=8.0)
    assert result.edges[1] < first
    cut = 0
    for lo, hi in zip(result.edges[:-1], result.edges[1:]):
        width = hi - lo
        assert _integrand_tail(integrand, lo, hi) <= tolerance * width / length
        if width < first * (1 - 1e-12):  # cut from the panel twice as wide on the bisection lattice
            root = start[numpy.searchsorted(start, lo, side="right") - 1]
            parent = root + 2 * width * numpy.floor((lo - root) / (2 * width) + 1e-9)
            assert _integrand_tail(integrand, parent, parent + 2 * width) > tolerance * 2 * width / length
            cut += 1
    assert cut > 0  # the case refines somewhere


def test_the_panels_graded_at_a_dip_are_kept_in_the_centerline_mesh():
    from simulate.scene.features import breakpoints
    from simulate.solvers.centerline import decide_mesh

    profile = _profile("0.01 + 0.99*tanh((s - 30)/0.2)**2")
    rate = lambda s: 0.3 / profile(s)
    edges = breakpoints(profile, 60.0)
    assert edges
    decision = decide_mesh(rate, 1.2, 2.0, 60.0, 1e-10, 10**7, edges, numpy.linspace(0.0, 60.0, 601))
    assert numpy.all(numpy.isin(edges, decision.grid.edges))
    assert decision.error <= 1e-10 and decision.note == ""


def test_a_narrow_stiff_bump_is_found_with_its_width():
    from simulate.scene.features import features

    (where, width), = features(_profile("1 + 0.5*exp(-((s - 65)/0.02)**2)"), 130.0)
    assert where == pytest.approx(65.0, abs=1e-12) and width == pytest.approx(0.02, rel=1e-9)
    (where, width), = features(_profile("2 - 0.3*exp(-((s - 20)/0.13)**2)"), 130.0)  # a shallow narrow dip too
    assert where == pytest.approx(20.0, abs=1e-12) and width == pytest.approx(0.13, rel=1e-9)


def test_an_oscillation_or_a_gentle_profile_is_no_feature():
    from simulate.scene.features import features

    assert features(_profile("1 + 0.1*sin(10*s)"), 130.0) == []
    assert features(_profile("1 + 0.1*sin(0.04*s + 2)"), 1e4) == []
    assert features(_profile("1 + 1e-9*exp(-((s - 65)/0.02)**2)"), 130.0) == []  # a bump of 1e-9 is rounding's size


def test_equal_panels_that_divide_uniform_samples_share_one_map_whatever_their_number():
    from simulate.solvers.spectral import MESH_SAMPLES, antiderivative_at, at_samples, integrate, mesh

    length = 100.0
    for count in (MESH_SAMPLES + 1, 4 * MESH_SAMPLES + 1):
        samples = numpy.linspace(0.0, length, count)
        grid = mesh(numpy.linspace(0.0, length, 5), samples)
        assert grid.layout is not None and grid.weights is None and grid.layout.shape == (32, (count - 1) // 4)
        assert grid.sample_count == count
        values = numpy.stack([numpy.cos(grid.points / 7), numpy.sin(grid.points / 3)]).reshape(2, 4, -1)
        _, offsets, _ = integrate(grid, values, (1.0, 0.0), points=False)
        found = at_samples(grid, values, offsets)
        exact = numpy.stack([7 * numpy.sin(samples / 7) + 1, 3 * (1 - numpy.cos(samples / 3))])
        assert numpy.max(numpy.abs(found - exact)) < 1e-13
        some = samples[::997]
        assert numpy.max(numpy.abs(found[:, ::997] - antiderivative_at(grid, values, offsets, some))) < 1e-13
    uneven = mesh(numpy.linspace(0.0, length, 4), numpy.linspace(0.0, length, MESH_SAMPLES + 1))  # 2^16 over 3 panels
    assert uneven.layout is None and uneven.weights is None  # built a chunk at a time


def _scaled_scene(name, length):
    from tests.simulate.units import as_text, change_units, shipped
    import rods
    return rods.loads(as_text(change_units(shipped(name), length, 1.0)), f"{name}.toml")


@pytest.mark.parametrize("name", ["fig2c", "straight_twisted", "inverse-nucleosome", "dna_ring", "lancret-untwisted"])
def test_the_length_unit_is_a_power_of_two_that_scales_with_the_lengths(name):
    """u (families.length_unit) is 2^k times as long when the lengths are, exactly; for any other factor
    it is within a factor sqrt(2) of it (the nearest power of two, on the log scale)."""
    import math
    from simulate.families import length_unit
    unit = length_unit(_scaled_scene(name, 1.0))
    assert math.frexp(unit)[0] == 0.5  # a power of two
    for k in (-97, -3, 1, 40, 99):
        assert length_unit(_scaled_scene(name, 2.0 ** k)) == math.ldexp(unit, k)
    for factor in (1e-30, 3e-7, 1e3, 7.7e29):
        ratio = length_unit(_scaled_scene(name, factor)) / (factor * unit)
        assert 2 ** -1.5 <= ratio <= 2 ** 1.5  # u rounds factor / kappa: within sqrt(2) of its own, and so of ours


def test_a_straight_rod_and_a_narrow_spike_do_not_set_the_unit_from_a_vanishing_or_a_local_rate():
    """A straight rod (theta' = 0) takes the unit of a rod that turns once over its length; a spike of the
    turning rate at a single probe point (a narrow dip of B, graded by the feature scan) does not make the
    unit of the whole rod tiny."""
    import math
    from simulate.families import REFERENCE_CURVATURE, TURN, length_unit
    straight = _scaled_scene("straight_twisted", 1.0)
    expected = REFERENCE_CURVATURE * straight.length / TURN
    assert expected / math.sqrt(2) <= length_unit(straight) <= expected * math.sqrt(2)
    import rods
    from tests.simulate.units import as_text, shipped
    document = shipped("fig1")
    # k_F = c / B: B dips to about 1e-6 over a width 1e-3 at s = 15, which is a probe point (15 = 128 L / 256)
    document["rod"]["bending"] = "1 + 0.4*sin(2*pi_over_10*s) - 0.999999*exp(-((s - 15)/0.001)**2)"
    spiky = rods.loads(as_text(document), "fig1.toml")
    assert spiky.bending(15.0) < 1e-5
    assert length_unit(spiky) == length_unit(_scaled_scene("fig1", 1.0))


def _fine_spacing(length):
    from simulate.scene import features

    cells = -(-(features._fine_count(length) - 1) // features.COARSENING)
    return length / (cells * features.COARSENING)


@settings(max_examples=60, deadline=None)
@given(narrow_gaussians)
def test_a_gaussian_bump_or_dip_of_a_drawn_width_is_found_where_it_is_as_the_dense_scan_finds_it(drawn):
    """The scan samples B finely only where its coarse differences say it is not smooth: a bump or a dip
    of any width down to the fine spacing, anywhere, is still found, with its width, and the dense scan
    (fine samples everywhere) finds the same."""
    from simulate.scene import features

    length, where, u, amplitude = drawn
    fine = _fine_spacing(length)
    width = fine * (min(1.0, length / 100) / fine) ** u
    centre = where * length
    profile = _profile(f"1 + {amplitude!r}*exp(-((s - {centre!r})/{width!r})**2)")
    found = features.features(profile, length)
    assert len(found) == 1
    (x, w), = found
    assert x == pytest.approx(centre, abs=1e-12 * length) and w == pytest.approx(width, rel=1e-9)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(features, "COARSENING", 1)
        dense = features.features(profile, length)
    assert len(dense) == 1 and dense[0][0] == pytest.approx(x, abs=1e-12 * length) and dense[0][1] == pytest.approx(w, rel=1e-12)


def test_the_scan_samples_finely_only_where_b_is_not_smooth():
    from simulate.scene import features

    gentle = features._samples(_profile("1 + 0.1*sin(0.04*s + 2)"), 1e4)[0]
    assert gentle.size == -(-(features._fine_count(1e4) - 1) // features.COARSENING) + 1  # the coarse samples only
    s = features._samples(_profile("1 + 0.5*exp(-((s - 6543.21)/0.05)**2)"), 1e4)[0]
    spacing = numpy.diff(s)
    assert numpy.all(spacing > 0) and spacing.min() == pytest.approx(_fine_spacing(1e4), rel=1e-9)
    finely = s[1:][spacing < 2 * _fine_spacing(1e4)]
    assert finely.min() > 6543.21 - 2.0 and finely.max() < 6543.21 + 2.0  # around the bump only, not elsewhere
