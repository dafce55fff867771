"""Equilibrium verdicts are decided against the rounding of the residual, so no change of units moves them.

A residual is zero to rounding exactly where it lies inside the bound on its rounding (simulate.scene.rounding:
B' and the kernel, to every order). The shipped counterexample is caught at any scale and at
k_F = tau_F = 1e-6; exact equilibria pass at any scale, including a constant B written so that its
B' is rounding noise.
"""
import mpmath
import numpy
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rods
from simulate.scene.expressions import Profile
from simulate.scene.formula import parse
from tests.simulate.units import as_text, change_units, shipped
from tests.strategies import unit_factors

CANCELLING_ONE = "sqrt(s**2 + 2*s + 1) - s"  # B = 1 on s >= 0, but its B' evaluates to rounding noise, not to 0


def _circular_helix(bending, curvature=0.24, torsion=0.05):
    document = shipped("circular_helix_counterexample")
    document["rod"]["bending"] = bending
    document["solution"].update(curvature=curvature, torsion=torsion)
    document["output"]["want"] = ["curvature"]
    return document


def _planar(bending, torsional_moment=0.05):
    document = shipped("fig1")
    document["rod"].update(bending=bending, torsional_moment=torsional_moment)
    document["output"]["want"] = ["curvature"]
    return document


def _verdict(document, length=1.0, force=1.0):
    summary = rods.compute(rods.loads(as_text(change_units(document, length, force)), "verdict.toml")).summary
    return summary["verdict"], summary


@settings(max_examples=20)
@given(length=unit_factors(), force=unit_factors())
def test_the_circular_helix_counterexample_is_caught_in_any_units(length, force):
    for curvature in (0.24, 1e-6):  # the shipped helix, and a near-straight one
        verdict, summary = _verdict(_circular_helix("1 + 0.007*s", curvature, min(curvature, 0.05)), length, force)
        assert verdict == "not-an-equilibrium", (curvature, summary)
        assert summary["equilibrium_residual_max"] > summary["equilibrium_rounding_bound"]


@settings(max_examples=20)
@given(length=unit_factors(), force=unit_factors())
def test_exact_equilibria_pass_in_any_units(length, force):
    for bending in ("2.5", CANCELLING_ONE):
        assert _verdict(_circular_helix(bending), length, force)[0] == "equilibrium", bending
        assert _verdict(_circular_helix(bending, 1e-6, 1e-6), length, force)[0] == "equilibrium", bending
        assert _verdict(_planar(bending), length, force)[0] == "equilibrium", bending
    assert _verdict(_planar("1 + 0.007*s"), length, force)[0] == "not-an-equilibrium"


def test_the_si_scale_counterexample_of_the_issue_is_caught():
    """B and M3 times 2e-28 gave a residual of 3.4e-32, which passed a fixed 1e-12."""
    document = shipped("circular_helix_counterexample")
    document["rod"].update(bending="2e-28*(1 + 0.007*s)", torsional_moment=1e-29)
    verdict, summary = _verdict(document)
    assert verdict == "not-an-equilibrium" and summary["equilibrium_residual_max"] == pytest.approx(3.36e-32)
    verdict, summary = _verdict(_circular_helix("1 + 0.007*s", 1e-6, 1e-6))
    assert verdict == "not-an-equilibrium" and summary["equilibrium_residual_max"] == pytest.approx(1.4e-14)


@pytest.mark.parametrize("text", ["1 + 0.007*s", "1 + 0.1*sin(0.04*s + 2)", CANCELLING_ONE, "exp(s/10)/(1 + s)**3 + log(2 + s)*tan(0.01*s)",
                                  "cosh(s/50)**2 - sinh(s/50)**2 + sqrt(1 + s)**3", "(1 + s/7)**(-2) + abs(s - 3)*tanh(s)"])
def test_the_rounding_bound_of_a_profile_and_its_derivatives_holds_against_40_digits(text):
    profile = Profile(parse(text, {}, "t"), text, "t")
    points = numpy.linspace(0.0, 130.0, 97)
    for order in range(3):
        values, bound = profile(points, order), profile.rounding_bound(points, order)
        with mpmath.workdps(40):
            exact = numpy.array([float(profile.high_precision(mpmath.mpf(x), order) - mpmath.mpf(v)) for x, v in zip(points, values)])
        assert numpy.all(numpy.abs(exact) <= bound), (order, numpy.max(numpy.abs(exact) - bound))
        # and tight: over the rod, within 1e3 of the largest error (or of an ulp of the largest value, where all are exact)
        assert bound.max() <= 1e3 * max(numpy.abs(exact).max(), numpy.spacing(numpy.abs(values).max())), order


@settings(max_examples=30)
@given(scale=st.floats(1e-30, 1e30))
def test_a_residual_inside_its_rounding_bound_only_when_the_stiffness_is_constant(scale):
    """B' = 0 only where B is constant; any slope, however small against B, is not rounding."""
    for slope, constant in ((0.0, True), (1e-12, False), (0.007, False)):
        document = _circular_helix(f"{scale!r}*(1 + {slope!r}*s)")
        assert (_verdict(document)[0] == "equilibrium") == constant, (scale, slope)
