"""The clamped conjugate-point test: Greenhill, the matrix exponential, a discretised Hessian, the scenes."""
import json
from pathlib import Path

import mpmath
import numpy
import pytest

import rods
from generated import mpmath_kernels, numpy_kernels
from simulate.solvers import stability
from simulate.compute import validate
from simulate.scene.errors import SceneError

from . import discrete_rod

SCENES = Path(__file__).resolve().parents[2] / "scenes"
GREENHILL = 8.98681891581813  # twice the first positive root of tan x = x
GREENHILL_SCENE = (SCENES / "greenhill.toml").read_text()


def _greenhill(length, bending, twisting, moment):
    text = (GREENHILL_SCENE.replace("length = 12", f"length = {length!r}").replace('bending = "1"', f'bending = "{bending!r}"')
            .replace('twisting = "0.7"', f'twisting = "{twisting!r}"').replace("torsional_moment = 1.0", f"torsional_moment = {moment!r}"))
    return rods.loads(text, "greenhill")


@pytest.mark.parametrize("bending, twisting, moment", [(1.0, 0.7, 1.0), (2.5, 0.1, 0.3), (0.4, 9.0, -2.0), (1.0, 1.0, 1.0)])
def test_greenhill_clamped_value_for_any_twisting_stiffness(bending, twisting, moment):
    exact = GREENHILL * bending / abs(moment)
    summary = rods.compute(_greenhill(1.5 * exact, bending, twisting, moment), want=["stability"]).summary
    error = abs(summary["critical_length"] - exact)
    assert error <= 1e-10 * exact
    assert error <= summary["critical_length_error"] <= 1e-10 * exact
    assert summary["clamped_stable"] is False


def test_greenhill_is_a_double_root_that_the_measure_only_touches():
    """The straight rod is symmetric about its axis: the determinant touches zero without changing sign."""
    scene = _greenhill(12.0, 1.0, 0.7, 1.0)
    found = stability.critical_length(stability.jacobi_matrix(scene, validate(scene)[1]),
                                      12.0, whole_rod=True)
    assert found.conjugate_points == [pytest.approx(GREENHILL, rel=1e-12)]
    before = found.measure[(found.nodes > 1.0) & (found.nodes < GREENHILL - 0.1)]
    after = found.measure[found.nodes > GREENHILL + 0.1]
    assert numpy.all(before > 0) and numpy.all(after > 0)  # no sign change, and not singular at every s
    assert numpy.min(numpy.abs(found.measure[numpy.abs(found.nodes - GREENHILL) < 0.2])) < 0.05


def test_a_rod_shorter_than_its_critical_length_is_clamped_stable():
    summary = rods.compute(_greenhill(0.9 * GREENHILL, 1.0, 0.7, 1.0), want=["stability"]).summary
    assert summary["critical_length"] is None and summary["clamped_stable"] is True


def _helix_matrix(twisting, curvature=0.24, moment=0.05):
    """The homogeneous free-standing helix (B = 1, tau_F = M3, F = 0): A is constant in the Frenet frame."""
    return lambda points: numpy.broadcast_to(numpy_kernels.jacobi_matrix(1.0, twisting, curvature, moment, 0.0, 0.0, 0.0, moment),
                                             (numpy.size(points), 12, 12)).copy()


def _exponential_roots(twisting, guesses, curvature="0.24", moment="0.05"):
    """Roots of det of the kinematic block of expm(A s) applied to the clamped start, at 30 digits."""
    with mpmath.workdps(30):
        matrix = mpmath_kernels.jacobi_matrix(1, mpmath.mpf(twisting), mpmath.mpf(curvature), mpmath.mpf(moment), 0, 0, 0,
                                              mpmath.mpf(moment))
        determinant = lambda s: mpmath.det(mpmath.expm(matrix * s)[0:6, 6:12])
        return [float(mpmath.findroot(determinant, mpmath.mpf(g))) for g in guesses]


@pytest.mark.parametrize("twisting", ["1", "1.7"])
def test_conjugate_points_agree_with_the_matrix_exponential(twisting):
    found = stability.critical_length(_helix_matrix(float(twisting)), 60.0, whole_rod=True)
    assert len(found.conjugate_points) >= 2
    exact = _exponential_roots(twisting, found.conjugate_points[:2])
    for computed, reference in zip(found.conjugate_points, exact):
        assert abs(computed - reference) <= 1e-10 * reference
    assert abs(found.critical_length - exact[0]) <= found.error <= 1e-10 * exact[0]


def test_a_discretised_hessian_changes_sign_at_the_critical_length_at_second_order():
    """B = C = 1 helix: k = (0, k_F, tau_F) in the director frame, F = 0, so the energy Hessian alone decides."""
    computed = stability.critical_length(_helix_matrix(1.0), 40.0).critical_length
    strain, stiffness = numpy.array([0.0, 0.24, 0.05]), numpy.ones(3)
    lengths = [discrete_rod.critical(n, strain, stiffness, 0.9 * computed, 1.1 * computed) for n in (40, 80, 160)]
    order = numpy.log2((lengths[0] - lengths[1]) / (lengths[1] - lengths[2]))
    assert 1.8 < order < 2.2, (lengths, order)
    extrapolated = lengths[2] + (lengths[2] - lengths[1]) / (2 ** order - 1)
    assert abs(extrapolated - computed) <= 1e-5 * computed, (extrapolated, computed)
    below, above = (discrete_rod.lowest(f * lengths[2], 160, strain, stiffness) for f in (0.99, 1.01))
    assert below > 0 > above


@pytest.mark.parametrize("path", sorted(SCENES.glob("*.toml")), ids=lambda p: p.stem)
def test_every_shipped_open_scene_reports_its_critical_length(path):
    scene = rods.load(path)
    if scene.twisting is None:
        with pytest.raises(SceneError, match="twisting.*stability needs C"):
            rods.compute(scene, want=["stability"])
        return
    if scene.family == "ring" and scene.settings["curvature"] * scene.length > 6.28 or scene.settings.get("closed"):
        with pytest.raises(SceneError, match="closes into a ring"):
            rods.compute(scene, want=["stability"])
        return
    summary = rods.compute(scene, want=["stability"]).summary
    if summary["verdict"] != "equilibrium":
        assert "critical_length" not in summary  # nothing is computed past a failed verdict
        return
    assert summary["clamped_stable"] is (summary["critical_length"] is None)
    if summary["critical_length"] is not None:
        assert 0 < summary["critical_length"] <= scene.length
        assert summary["critical_length_error"] <= 1e-10 * summary["critical_length"]


def test_the_fig2_scenes_write_the_critical_length_and_the_stability_figure(tmp_path):
    from rods.cli import main

    assert main(["scene", str(SCENES / "fig2b.toml"), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "fig2b" / "summary.json").read_text())
    assert summary["critical_length"] == pytest.approx(30.8923059275, rel=1e-9)
    assert summary["conjugate_points"][0] == summary["critical_length"]
    assert (tmp_path / "fig2b" / "stability.png").read_bytes().startswith(b"\x89PNG")


def test_stability_refuses_a_missing_twisting_stiffness_by_name():
    text = GREENHILL_SCENE.replace('twisting = "0.7"\n', "")
    with pytest.raises(SceneError, match=r"\[rod\].*missing key 'twisting': stability needs C\(s\)"):
        rods.loads(text, "greenhill")


def test_stability_refuses_a_closed_ring():
    with pytest.raises(SceneError, match="closes into a ring.*isoperimetric"):
        rods.compute(rods.load(SCENES / "twisted_ring.toml"), want=["stability"])


def test_a_non_positive_twisting_stiffness_is_refused_before_the_test_runs():
    """The Legendre condition (jac_legendre): C > 0 is proved on [0, L], not assumed."""
    scene = rods.loads(GREENHILL_SCENE.replace('twisting = "0.7"', 'twisting = "cos(s)"'), "greenhill")
    with pytest.raises(SceneError, match="twisting"):
        rods.compute(scene)


@pytest.mark.parametrize("name, twisting", [("lancret-nonfree", "1 + 0.3*sin(s)"), ("twisted_ring", None), ("fig2c", None)])
def test_a_rigid_rotation_of_the_equilibrium_solves_the_jacobi_equations(name, twisting):
    """w = a, delta x = a x x, delta F = a x F, delta M = a x M for a fixed axis a: on a loaded Lancret
    helix (F != 0), an open ring arc with its tension, and Fig. 2c; in Frenet components (n, b, t)."""
    text = (SCENES / f"{name}.toml").read_text()
    if twisting:
        text = text.replace("[rod]\n", f'[rod]\ntwisting = "{twisting}"\n', 1)
    text = text.replace("length = 25.132741228718345", "length = 20")  # an open arc of the ring
    scene = rods.loads(text, name)
    result = rods.compute(scene, want=["frenet-frame", "centerline", "force", "moment"])
    s = result.s
    frame = result["frenet-frame"].reshape(-1, 3, 3)  # rows t, n, b
    basis = numpy.stack([frame[:, 1], frame[:, 2], frame[:, 0]], axis=1)  # rows n, b, t
    axis = numpy.array([0.3, -0.5, 0.8])
    centre = result["centerline"].mean(axis=0)  # the rotation is about a point of the rod: delta x stays small
    space = [numpy.broadcast_to(axis, (s.size, 3)), numpy.cross(axis, result["centerline"] - centre),
             numpy.cross(axis, numpy.einsum("kij,ki->kj", basis, result["force"])),  # F from (n, b, t) to space
             numpy.cross(axis, result["moment"])]
    y = numpy.concatenate([numpy.einsum("kij,kj->ki", basis, v) for v in space], axis=1)
    matrix = stability.jacobi_matrix(scene, validate(scene)[1])(s)
    h = s[1] - s[0]
    rate = (y[:-4] - 8 * y[1:-3] + 8 * y[3:-1] - y[4:]) / (12 * h)  # fourth-order central differences
    residual = rate - numpy.einsum("kij,kj->ki", matrix[2:-2], y[2:-2])
    assert numpy.max(numpy.abs(residual)) <= 1e-6 * (1 + numpy.max(numpy.abs(y))), numpy.max(numpy.abs(residual), axis=0)


from hypothesis import given, strategies as st  # noqa: E402


@given(curvature=st.floats(0.05, 0.5), moment=st.floats(0.01, 0.2), bending=st.floats(0.5, 2.0), twisting=st.floats(0.3, 3.0))
def test_homogeneous_helices_agree_with_the_exponential_of_their_constant_matrix(curvature, moment, bending, twisting):
    """Any free-standing homogeneous helix (tau_F = M3 / B, F = 0): the first conjugate point from the
    Magnus search is a root of det of the kinematic block of expm(A s) (SciPy), and nothing earlier is."""
    from scipy.linalg import expm
    from scipy.optimize import brentq

    matrix = numpy_kernels.jacobi_matrix(bending, twisting, curvature, moment / bending, 0.0, 0.0, 0.0, moment)
    search = lambda points: numpy.broadcast_to(matrix, (numpy.size(points), 12, 12)).copy()
    length = 40.0 / numpy.hypot(curvature, moment / bending)
    found = stability.critical_length(search, length)

    def measure(s):
        clamped = expm(matrix * s)[:, 6:]
        return numpy.linalg.det(clamped[:6]) / numpy.sqrt(numpy.linalg.det(clamped.T @ clamped))

    grid = numpy.linspace(length / 40, length, 400)  # below L/40 the measure is rounding-sized (the clamped zero)
    values = numpy.array([measure(s) for s in grid])
    changes = numpy.nonzero(numpy.diff(numpy.sign(values)))[0]
    if found.critical_length is None:
        assert changes.size == 0
        return
    first = grid[changes[0]] if changes.size else None
    assert first is not None and first >= found.critical_length - 2 * (grid[1] - grid[0])  # no earlier sign change
    root = brentq(measure, found.critical_length * (1 - 1e-6), found.critical_length * (1 + 1e-6), xtol=1e-15)
    assert abs(root - found.critical_length) <= 1e-9 * root


@given(amplitude=st.floats(0.0, 0.6), scale=st.floats(0.3, 4.0))
def test_scaling_b_c_and_m3_together_leaves_the_critical_length_unchanged(amplitude, scale):
    """B, C, M3 -> lambda B, lambda C, lambda M3 with beta fixed is the same equilibrium, moments scaled: A's
    kinematic rows scale by 1/lambda against delta M, so the conjugate points stay where they are."""
    text = (SCENES / "fig2c.toml").read_text().replace('bending = "1 + 0.1*sin(0.04*s + 2)"', f'bending = "{scale!r}*(1 + {amplitude!r}*sin(0.04*s + 2))"')
    text = text.replace('twisting = "1"', f'twisting = "{scale!r}"').replace("torsional_moment = 0.05", f"torsional_moment = {0.05 * scale!r}")
    text = text.replace("initial_curvature = 0.22", "lancret_ratio = 4.8")
    base = (SCENES / "fig2c.toml").read_text().replace('bending = "1 + 0.1*sin(0.04*s + 2)"', f'bending = "1 + {amplitude!r}*sin(0.04*s + 2)"')
    base = base.replace("initial_curvature = 0.22", "lancret_ratio = 4.8")
    scaled = rods.compute(rods.loads(text, "scaled"), want=["stability"]).summary
    plain = rods.compute(rods.loads(base, "plain"), want=["stability"]).summary
    assert abs(scaled["critical_length"] - plain["critical_length"]) <= 1e-9 * plain["critical_length"]


def test_a_ring_arc_and_a_circular_helix_of_uniform_b_report_their_critical_lengths():
    arc = (SCENES / "twisted_ring.toml").read_text().replace("length = 25.132741228718345", "length = 20")
    ring = rods.compute(rods.loads(arc, "arc"), want=["stability"]).summary
    helix = rods.compute(rods.loads("""
[rod]
length = 80
bending = "1"
twisting = "1.3"
torsional_moment = 0.05
[solution]
family = "circular-helix"
curvature = 0.24
torsion = 0.05
[output]
want = ["stability"]
""", "uniform_helix"), want=["stability"]).summary
    for summary in (ring, helix):
        assert summary["verdict"] == "equilibrium" and summary["clamped_stable"] is (summary["critical_length"] is None)
    assert helix["critical_length"] is not None and helix["critical_length_error"] <= 1e-10 * helix["critical_length"]
    same = stability.critical_length(_helix_matrix(1.3), 80.0).critical_length  # tau_F = M3 / B: the free-standing helix
    assert abs(helix["critical_length"] - same) <= 1e-10 * same


# --- verdicts that hold on every input (issue 22) and the blind spots of issue 26 -----------------------------

import math  # noqa: E402

from hypothesis import example, settings  # noqa: E402

from tests import strategies  # noqa: E402

EULER = 2 * math.pi / math.sqrt(0.3)  # clamped-clamped buckling length of B = 1 under a push of 0.3


def _elastica(curvature, push=0.3, length=20.0, bending="1", twisting="1", want="stability"):
    return rods.loads(f"""
[rod]
length = {length!r}
bending = "{bending}"
twisting = "{twisting}"
[solution]
family = "elastica"
initial_curvature = {curvature!r}
force = [{-push!r}, 0.0]
[output]
want = ["{want}"]
""", "elastica")


def _straight(length, bending="1", twisting="1", moment=1.0, tension=None):
    pulled = "" if tension is None else f"tension = {tension!r}\n"
    return rods.loads(f"""
[rod]
length = {length!r}
bending = "{bending}"
twisting = "{twisting}"
torsional_moment = {moment!r}
[solution]
family = "straight"
{pulled}[output]
want = ["stability"]
""", "straight")


def _stability(scene):
    return rods.compute(scene, want=["stability"]).summary


def _agrees(summary, exact):
    return abs(summary["critical_length"] - exact) <= summary["critical_length_error"] <= 1e-10 * exact


def test_a_straight_elastica_under_a_push_buckles_at_eulers_length():
    """k_F(0) = 0 and F along the tangent: the elastica is the straight rod, decided as such (jac_straight)."""
    summary = _stability(_elastica(0.0))
    assert summary["clamped_stable"] is False and _agrees(summary, EULER)


def test_a_straight_elastica_under_tension_never_buckles():
    summary = _stability(_elastica(0.0, push=-0.3, length=60.0))
    assert summary["clamped_stable"] is True and summary["critical_length"] is None


def _twisted_and_pulled(bending, moment, tension, guess):
    """First L > 0 where the clamped lateral modes 1, s, e^{r s} of B u'''' - i M3 u''' - T u'' = 0 (u = x + i y) fit
    u = u' = 0 at both ends; the determinant times e^{-i M3 L / 2B} is imaginary."""
    with mpmath.workdps(30):
        B, M, T = (mpmath.mpf(repr(x)) for x in (bending, moment, tension))
        root = mpmath.sqrt(4 * B * T - M * M + 0j)
        r1, r2 = (1j * M + root) / (2 * B), (1j * M - root) / (2 * B)

        def determinant(L):
            e1, e2 = mpmath.exp(r1 * L), mpmath.exp(r2 * L)
            matrix = mpmath.matrix([[1, 0, 1, 1], [0, 1, r1, r2], [1, L, e1, e2], [0, 1, r1 * e1, r2 * e2]])
            return mpmath.im(mpmath.det(matrix) * mpmath.exp(-1j * M * L / (2 * B)))

        grid = [guess * k / 400 for k in range(1, 441)]
        values = [determinant(mpmath.mpf(x)) for x in grid]
        first = next(k for k in range(1, len(grid)) if values[k - 1] * values[k] < 0)
        return float(mpmath.findroot(determinant, (mpmath.mpf(grid[first - 1]), mpmath.mpf(grid[first])), solver="anderson"))


@pytest.mark.parametrize("bending, moment, tension", [(1.0, 1.0, 0.1), (2.0, -0.5, 0.02), (1.0, 0.0, -0.3), (0.5, 2.0, -1.0)])
def test_a_straight_rod_under_tension_and_twist_meets_the_lateral_closed_form(bending, moment, tension):
    """Greenhill with an axial force (tension > 0 pulls, < 0 pushes: Euler for M3 = 0), decided on jac_straight."""
    load = max(abs(moment) / bending, math.sqrt(abs(tension) / bending))
    summary = _stability(_straight(40.0 / load, bending=repr(bending), moment=moment, tension=tension))
    exact = _twisted_and_pulled(bending, moment, tension, summary["critical_length"] or 40.0 / load)
    assert summary["clamped_stable"] is False and _agrees(summary, exact)


@settings(max_examples=6)
@given(curvature=strategies.small_curvatures)
@example(curvature=1e-4)
def test_the_elastica_meets_euler_as_its_curvature_goes_to_zero(curvature):
    """Limit continuity: the pushed elastica from k_F(0) -> 0 tends to the straight answer, quadratically in the
    amplitude a = k_F(0) / sqrt(P) of its (nearly sinusoidal) angle; the coefficient bound is 4 a^2 L_Euler."""
    summary = _stability(_elastica(curvature))
    amplitude = curvature / math.sqrt(0.3)
    assert summary["clamped_stable"] is False
    assert abs(summary["critical_length"] - EULER) <= 4 * amplitude ** 2 * EULER + summary["critical_length_error"]


def _oscillating_greenhill(amplitude, frequency, length=9.5):
    return _straight(length, bending=f"1 + {amplitude!r}*sin({frequency!r}*s)", twisting="0.7", moment=1.0)


@settings(max_examples=3)
@given(amplitude=strategies.oscillation_amplitudes)
@example(amplitude=0.5)
def test_a_stiffness_oscillating_ever_faster_converges_to_its_homogenised_answer(amplitude):
    """B = 1 + a sin(omega s): 1/B averages to 1 / sqrt(1 - a^2), so Greenhill's length tends to
    L_hom = 8.98681891581813 sqrt(1 - a^2), within a L_hom / (2 omega) (first-order averaging: O(a / omega),
    the constant depending on the phase omega L; measured at most a L_hom / (3.4 omega) for a <= 0.6)."""
    homogenised = GREENHILL * math.sqrt(1 - amplitude ** 2)
    for omega in (100.0, 1000.0):
        summary = _stability(_oscillating_greenhill(amplitude, omega))
        assert abs(summary["critical_length"] - homogenised) <= amplitude * homogenised / (2 * omega)


def test_a_stiffness_faster_than_the_step_budget_is_refused_by_name_or_resolved():
    """1e4: never "stable, error 0". Either resolved (then nearer the homogenised value than 1e3 is) or refused
    with the profile and the step budget named."""
    homogenised = GREENHILL * math.sqrt(0.75)
    try:
        summary = _stability(_oscillating_greenhill(0.5, 1e4))
    except SceneError as error:
        assert "step budget" in str(error) and "sin(10000.0*s)" in str(error), str(error)
        return
    near = abs(_stability(_oscillating_greenhill(0.5, 1e3))["critical_length"] - homogenised)
    assert summary["clamped_stable"] is False and abs(summary["critical_length"] - homogenised) <= near


def _scaled_greenhill(lam, phi, bending="1", moment=1.0, length=12.0):
    return _straight(lam * length, bending=f"{phi * lam * lam!r}*({bending.format(s=f'(s/{lam!r})')})",
                     twisting=repr(0.7 * phi * lam * lam), moment=phi * lam * moment)


def _scaled_helix(lam, phi, moment=0.05):
    return rods.loads(f"""
[rod]
length = {40 * lam!r}
bending = "{phi * lam * lam!r}*(1 + 0.1*sin(0.04*(s/{lam!r}) + 2))"
twisting = "{phi * lam * lam!r}"
torsional_moment = {phi * lam * moment!r}
[solution]
family = "generalized-helix"
initial_curvature = {0.22 / lam!r}
[output]
want = ["stability"]
""", "helix")


def _scaled_elastica(lam, phi):
    return _elastica(0.3 / lam, push=0.3 * phi, length=20.0 * lam, bending=f"{phi * lam * lam!r}*(1 - 0.5*(s/{lam!r})/30)",
                     twisting=repr(phi * lam * lam))


def _same_verdict_scaled(plain, scaled, lam):
    assert scaled["clamped_stable"] is plain["clamped_stable"]
    assert scaled["computed"]["stability"]["evaluations"] == plain["computed"]["stability"]["evaluations"]
    if plain["critical_length"] is not None:
        difference = abs(scaled["critical_length"] - lam * plain["critical_length"])
        assert difference <= scaled["critical_length_error"] + lam * plain["critical_length_error"]


@settings(max_examples=6)
@given(units=strategies.unit_changes)
@example(units=(1.0, 0.002))
@example(units=(1.0, 3000.0))
def test_a_change_of_units_leaves_the_verdict_and_the_step_count_and_scales_the_critical_length(units):
    """s -> lambda s, forces -> phi forces: the march is nondimensionalised, so even its step count is unchanged."""
    lam, phi = units
    for build in (_scaled_greenhill, _scaled_helix, _scaled_elastica):
        _same_verdict_scaled(_stability(build(1.0, 1.0)), _stability(build(lam, phi)), lam)


def test_greenhill_in_small_units_is_found_at_its_length():
    """The issue's B = C = 0.002, M3 = 0.0002: 89.8681891581813, in as many steps as B = C = 1, M3 = 0.1."""
    small = _stability(_straight(100.0, bending="0.002", twisting="0.002", moment=0.0002))
    plain = _stability(_straight(100.0, bending="1", twisting="1", moment=0.1))
    assert _agrees(small, 10 * GREENHILL) and small["computed"]["stability"]["evaluations"] == plain["computed"]["stability"]["evaluations"]


def test_a_strongly_twisted_rod_is_found_within_the_budget():
    """M3 = 3000 on L = 12: the critical length 0.003 is reached in the first few hundred steps."""
    summary = _stability(_greenhill(12.0, 1.0, 0.7, 3000.0))
    assert _agrees(summary, GREENHILL / 3000)


@settings(max_examples=4)
@given(units=strategies.unit_changes)
def test_the_mirror_image_has_the_same_critical_length(units):
    """M3 -> -M3 (tau_F -> -tau_F): the mirrored rod buckles at the same length."""
    lam, _ = units
    for build in (lambda m: _scaled_helix(lam, 1.0, moment=m), lambda m: _scaled_greenhill(lam, 1.0, "1 + 0.3*sin(0.5*{s})", m)):
        right, left = _stability(build(0.05)), _stability(build(-0.05))
        assert right["clamped_stable"] is left["clamped_stable"]
        if right["critical_length"] is not None:
            assert abs(right["critical_length"] - left["critical_length"]) <= right["critical_length_error"] + left["critical_length_error"]


def test_a_rod_a_hair_shorter_than_greenhills_length_is_stable_and_a_hair_longer_is_not():
    """The root must lie in (0, L]: L* (1 -+ 1e-12) are decided either way, the estimate being 1e-15 of L*."""
    shorter = _stability(_greenhill(GREENHILL * (1 - 1e-12), 1.0, 0.7, 1.0))
    longer = _stability(_greenhill(GREENHILL * (1 + 1e-12), 1.0, 0.7, 1.0))
    assert shorter["clamped_stable"] is True and shorter["critical_length"] is None and not shorter["warnings"]
    assert longer["clamped_stable"] is False and longer["critical_length"] <= GREENHILL * (1 + 1e-12)
    assert _agrees(longer, GREENHILL) and not longer["warnings"]


def test_a_rod_at_greenhills_length_to_rounding_is_reported_within_the_error():
    """|L - L*| below the estimate: the verdict is given with a warning that it is within the error, and a
    reported critical length never exceeds L."""
    summary = _stability(_greenhill(GREENHILL, 1.0, 0.7, 1.0))
    assert summary["critical_length"] is None or summary["critical_length"] <= GREENHILL
    assert any("within" in w and "error" in w for w in summary["warnings"]), summary["warnings"]


def test_the_two_mesh_estimate_is_twice_the_error_of_the_finer_mesh(monkeypatch):
    """Where truncation is far above rounding (B = 1 + 0.5 sin 2s on a mesh coarser than the resolution rule
    allows), the estimate |L_n - L_2n| / 31 is about twice the true error of L_2n (63 / 31 for a sixth-order
    method): not the same, not four times."""
    scene = _straight(12.0, bending="1 + 0.5*sin(2*s)", twisting="0.7", moment=1.0)
    matrix = stability.jacobi_matrix(scene, validate(scene)[1])
    reference = stability.critical_length(matrix, 12.0, refinement=8)
    monkeypatch.setattr(stability, "RESOLVED", 1.0)
    found = stability.critical_length(matrix, 12.0, target=1e-3, refinement=0.5)
    true = abs(found.critical_length - reference.critical_length)
    assert true > 1e4 * (stability.ROUNDING * reference.critical_length + reference.error)  # truncation decides
    assert 1.5 * true <= found.error <= 3 * true, (found.error, true)


def test_a_mesh_that_does_not_resolve_a_is_refined_before_its_estimate_is_believed(monkeypatch):
    """On 32 steps the same rod's two-mesh estimate is five times below its error: the resolution rule
    (h times A's change over a step at most RESOLVED) refines past such meshes."""
    scene = _straight(12.0, bending="1 + 0.5*sin(2*s)", twisting="0.7", moment=1.0)
    matrix = stability.jacobi_matrix(scene, validate(scene)[1])
    reference = stability.critical_length(matrix, 12.0, refinement=8).critical_length
    found = stability.critical_length(matrix, 12.0, target=1e-3, refinement=0.25)
    assert abs(found.critical_length - reference) <= found.error
    monkeypatch.setattr(stability, "RESOLVED", 1.0)
    unresolved = stability.critical_length(matrix, 12.0, target=1e-3, refinement=0.25)
    assert unresolved.steps < found.steps and abs(unresolved.critical_length - reference) > unresolved.error


def test_the_whole_rod_beyond_the_step_budget_ends_in_a_note_not_a_hang(monkeypatch):
    """Greenhill at L = 1e5 with the measure over the whole rod: the critical length is computed and the
    measure is cut where the step budget ends, with the budget named (a budget of 2^12 here, to be quick)."""
    monkeypatch.setattr(stability, "MAX_STEPS", 1 << 12)
    scene = _greenhill(1e5, 1.0, 0.7, 1.0)
    found = stability.critical_length(stability.jacobi_matrix(scene, validate(scene)[1]), 1e5, whole_rod=True)
    assert abs(found.critical_length - GREENHILL) <= found.error and "step budget of 4096" in found.note
    assert found.nodes.size == 4097 and found.nodes[-1] < 1e5


def test_a_stable_rod_longer_than_the_step_budget_is_refused_naming_it(monkeypatch):
    """A pulled straight rod never buckles; on a budget of 2^10 steps its length 1e4 cannot be marched: refused."""
    monkeypatch.setattr(stability, "MAX_STEPS", 1 << 10)
    with pytest.raises(SceneError, match=r"\[rod\] length.*step budget of 1024 steps"):
        _stability(_straight(1e4, moment=0.0, tension=1.0))


def test_the_critical_length_inherits_the_elasticas_error():
    """At a loose tolerance the elastica is computed on a coarse mesh: the critical length's estimate
    covers its distance to the critical length of an elastica computed at 1e-12."""
    loose = rods.compute(rods.loads(_elastica_text(1e-5), "loose"), want=["stability"]).summary
    tight = rods.compute(rods.loads(_elastica_text(1e-12), "tight"), want=["stability"]).summary
    assert abs(loose["critical_length"] - tight["critical_length"]) <= loose["critical_length_error"]
    assert loose["critical_length_error"] > tight["critical_length_error"]


def _elastica_text(tolerance):
    return f"""
[rod]
length = 30
bending = "1 - 0.5*s/30"
twisting = "1"
[solution]
family = "elastica"
initial_curvature = 0.6
force = [-0.3, 0.0]
[output]
want = ["stability"]
tolerance = {tolerance!r}
"""
