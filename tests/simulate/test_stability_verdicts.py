"""Stability verdicts that hold on every input (issue 22) and the blind spots of issue 26: straight rods decided by
the family, limits, fast variation, units, mirror images, roots at L, the two-mesh factor, budgets, inherited errors."""
import math

import mpmath
import pytest
from hypothesis import example, given, settings

import rods
from simulate.compute import validate
from simulate.scene.errors import SceneError
from simulate.solvers import stability
from tests import strategies

from .test_stability import GREENHILL, _greenhill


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
    measure is cut where its step budget ends, with the budget named (a budget of 2^12 here, to be quick)."""
    monkeypatch.setattr(stability, "FIGURE_STEPS", 1 << 12)
    scene = _greenhill(1e5, 1.0, 0.7, 1.0)
    found = stability.critical_length(stability.jacobi_matrix(scene, validate(scene)[1]), 1e5, whole_rod=True)
    assert abs(found.critical_length - GREENHILL) <= found.error and "step budget of 4096" in found.note
    assert found.conjugate_points[0] == found.critical_length and all(p < found.nodes[-1] for p in found.conjugate_points)
    assert found.nodes.size == 4097 and found.nodes[-1] < 1e5


def test_a_stable_rod_longer_than_the_step_budget_is_refused_naming_it(monkeypatch):
    """A pulled straight rod never buckles; on a budget of 2^10 steps its length 1e4 cannot be marched: refused."""
    monkeypatch.setattr(stability, "MAX_STEPS", 1 << 10)
    with pytest.raises(SceneError, match=r"\[rod\] length.*step budget of 1024 steps"):
        _stability(_straight(1e4, moment=0.0, tension=1.0))


def test_the_critical_length_inherits_the_elasticas_error():
    """A rod that softens twentyfold (B = 0.05 + 0.95 e^(-s/3)) on the coarsest elastica mesh (11 samples, tolerance
    1e-3) moves its critical length by 2.6e-7 from the elastica at 1e-12: the estimate covers that distance, which
    the conjugate-point search alone (about 1e-10) does not."""
    loose = _stability(rods.loads(_elastica_text(1e-3), "loose"))
    tight = _stability(rods.loads(_elastica_text(1e-12), "tight"))
    assert abs(loose["critical_length"] - tight["critical_length"]) <= loose["critical_length_error"]
    assert abs(loose["critical_length"] - tight["critical_length"]) > 1e3 * tight["critical_length_error"]


def _elastica_text(tolerance):
    return f"""
[rod]
length = 30
bending = "0.05 + 0.95*exp(-s/3)"
twisting = "1"
[solution]
family = "elastica"
initial_curvature = 0.1
force = [-0.05, 0.0]
[output]
want = ["stability"]
tolerance = {tolerance!r}
samples = 11
"""


# the slowest last: a guard run with -x reaches the quick ones first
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
