"""The paper's results re-asked under the general law: each verdict, and the circular-helix theorem's
generalization on random stiffness and intrinsic-strain profiles."""
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from functools import lru_cache

import mpmath
from sympy import Rational, S, expand, lambdify

from checks import general
from checks.general import ConstitutiveLaw, full_residuals, helix_conditions, natural_helix
from checks.solutions import FAILED, VERIFIED
from derive.law import GENERAL_ROD
from derive.model import C, kappa0, s, tau0
from derive.registry import result
from tests.strategies import nonconstant_profiles, stiffness_profiles

KAPPA, TAU = Rational(3, 10), Rational(1, 5)  # a circular helix's k_F, tau_F


def test_every_result_re_asked_under_the_general_law_is_decided_and_verified():
    rows = general.check_general()
    assert [row["name"][:2] for row in rows] == ["G0", "G1", "G2", "G3", "G4", "G5"]
    assert all(row["status"] == VERIFIED and row["residuals"] >= 3 for row in rows), [r["detail"] for r in rows]


def test_a_specialization_that_loses_a_step_fails_G0():
    planted = lambda label: result("dif2r") if label == "dif1r_gen" else result(label)
    assert general.g0_specializes(planted)["status"] == FAILED


def test_a_general_chain_with_the_intrinsic_curvature_dropped_fails_the_ring_and_helix_verdicts():
    planted = lambda label: specialize_kh2(result(label)) if label in ("d_gen", "e_gen", "f_gen") else result(label)
    assert general.g2_ring(planted)["status"] == FAILED
    assert general.g4_circular_helix(planted)["status"] == FAILED


def specialize_kh2(expr):
    from derive.law import kh2

    return expr.xreplace({kh2(s): S.Zero}).doit()


@lru_cache(maxsize=1)
def _generic_conditions():
    """(b), (c), (f) of a circular helix with xi = 0, kh1 = 0, every other function unknown (proved in G4)."""
    law = ConstitutiveLaw(GENERAL_ROD.B1, GENERAL_ROD.B2, C(s), S.Zero, GENERAL_ROD.kh2, GENERAL_ROD.kh3)
    return [r.subs({kappa0: KAPPA, tau0: TAU}) for r in helix_conditions(law)]


def _on(profiles, expr):
    """expr with the unknown functions replaced by the drawn profiles, as an mpmath function of s."""
    concrete = expr.xreplace(profiles).doit()
    return lambdify(s, concrete, "mpmath")


def _worst(profiles, residual, expected):
    """max |residual - expected| / (1 + |expected|) at a few points, and max |expected|, at 30 digits."""
    with mpmath.workdps(30):
        left, right = _on(profiles, residual), _on(profiles, expected)
        pairs = [(left(mpmath.mpf(x)), right(mpmath.mpf(x))) for x in POINTS]
        return max(abs(a - b) / (1 + abs(b)) for a, b in pairs), max(abs(b) for _, b in pairs)


POINTS = (0.7, 2.9, 5.3, 8.1)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bending_1=stiffness_profiles, bending_2=stiffness_profiles, twisting=stiffness_profiles,
       intrinsic=stiffness_profiles, scale=st.integers(-5, 5).map(lambda n: Rational(n, 10)))
def test_a_circular_helix_holds_iff_its_bending_and_torsional_moments_are_constant(bending_1, bending_2, twisting,
                                                                                  intrinsic, scale):
    """xi = 0, kh1 = 0: (b) and (f) are -2 tau m' + k t' and t' (m = B2 (k - kh2), t = C (tau - kh3)), whatever B1."""
    b, _, f = _generic_conditions()
    for kh2, kh3 in ((scale * intrinsic, scale * intrinsic / 2),  # drawn intrinsic strains
                     (KAPPA - Rational(1, 7) / bending_2, TAU - Rational(2, 9) / twisting)):  # moments made constant
        profiles = {GENERAL_ROD.B1: bending_1, GENERAL_ROD.B2: bending_2, C(s): twisting,
                    GENERAL_ROD.kh2: kh2, GENERAL_ROD.kh3: kh3}
        moment, torsional = (bending_2 * (KAPPA - kh2)).diff(s), (twisting * (TAU - kh3)).diff(s)
        assert _worst(profiles, f, torsional)[0] < 1e-25
        assert _worst(profiles, b, -2 * TAU * moment + KAPPA * torsional)[0] < 1e-25
    assert moment == torsional == 0  # the second pair: the helix holds on every drawn B1, B2, C


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bending_1=stiffness_profiles, bending_2=nonconstant_profiles, twisting=stiffness_profiles)
def test_no_circular_helix_on_a_nonconstant_B2_without_intrinsic_curvature(bending_1, bending_2, twisting):
    b, _, _ = _generic_conditions()
    profiles = {GENERAL_ROD.B1: bending_1, GENERAL_ROD.B2: bending_2, C(s): twisting, GENERAL_ROD.kh2: S.Zero,
                GENERAL_ROD.kh3: S.Zero}
    error, size = _worst(profiles, b - KAPPA * (twisting * TAU).diff(s), -2 * TAU * KAPPA * bending_2.diff(s))
    assert error < 1e-25 and size > 1e-12  # (b) is -2 tau k B2' + k (C tau)', and B2' is not zero somewhere


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bending_1=stiffness_profiles, bending_2=stiffness_profiles, twisting=stiffness_profiles, shape=nonconstant_profiles)
def test_a_naturally_helical_rod_is_stress_free_in_its_shape_on_any_profiles(bending_1, bending_2, twisting, shape):
    """The Lancret curve k_F = 2 tau_F with tau_F a random profile, as the rod's intrinsic shape."""
    residuals = full_residuals(*natural_helix(2 * shape / 5, shape / 5, bending_1, bending_2, twisting))
    assert all(expand(r) == 0 for r in residuals)
    off_shape = ConstitutiveLaw(bending_1, bending_2, twisting, S.Zero, 2 * shape / 5, shape / 5 + Rational(1, 10))
    assert any(expand(r) != 0 for r in full_residuals(off_shape, [S.Zero, 2 * shape / 5, shape / 5], [S.Zero] * 3))
