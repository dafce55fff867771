"""Every verdict can fail: each theorem step, each solution check and the zero test, on a counterexample.

A theorem is handed a planted fault (a derived result with an extra term, a wrong premise) and the
very step that guards against it must say NO; a solution check is handed a wrong solution that
breaks only what that check covers.
"""
import random
import re

import pytest
from sympy import Derivative, Matrix, Rational, S, sin

from checks.solutions import FAILED, VERIFIED, Solution, check_integrated, check_solution, paper_solutions
from checks.theorems import (t1_ring_exists_iff, t2_ring_only_planar, t3_circular_helix, t4_free_standing,
                             t5_homogeneous_lancret)
from checks.zero import is_zero, numeric_layer
from derive.model import B, C, M3, beta, kF, s, tau
from derive.registry import result as derived


def planted(label, change):
    """The derivation's results, with `change` applied to the one of `label`."""
    def result(name):
        value = derived(name)
        return change(value) if name == label else value
    return result


def steps(row):
    """description -> 'ok' / 'NO' / '?' of each step the theorem row lists."""
    checked = row["detail"].split(" Checked: ", 1)[1]
    return {what: mark for what, mark in re.findall(r"(.+?) \[(ok|NO|\?)\](?:; |$)", checked)}


def step(row, words):
    matches = [mark for what, mark in steps(row).items() if words in what]
    assert len(matches) == 1, (words, steps(row))
    return matches[0]


def test_the_unplanted_theorems_verify_every_step():
    for theorem in (t1_ring_exists_iff, t2_ring_only_planar, t3_circular_helix, t4_free_standing, t5_homogeneous_lancret):
        row = theorem()
        assert row["status"] == VERIFIED and set(steps(row).values()) == {"ok"}, row


@pytest.mark.parametrize("label, change, words", [
    ("dif_1", lambda e: e + Derivative(B(s), s), "(dif_1) holds for every B"),
    ("dif_2", lambda e: e + kF(s) * Derivative(B(s), s), "(dif_2) fixes f3"),
    ("dif_3", lambda e: e + kF(s) ** 2 * Derivative(B(s), s), "(dif_3) is exactly"),
    ("ring", lambda e: e.func(e.lhs, e.rhs + s), "(ring) satisfies it"),
])
def test_t1_steps_fail_on_planted_faults(label, change, words):
    row = t1_ring_exists_iff(planted(label, change))
    assert row["status"] == FAILED and step(row, words) == "NO"


def test_t2_steps_fail_on_planted_faults():
    row = t2_ring_only_planar(planted("p1", lambda e: e + kF(s) ** 2))
    assert row["status"] == FAILED and step(row, "is M3 k_F'") == "NO"
    row = t2_ring_only_planar(planted("p1", lambda e: e + M3 * s))  # M3 (k_F' + s) = 0: k_F = -s^2/2 + C1
    assert step(row, "gives k_F constant") == "NO"


def test_t3_steps_fail_on_planted_faults_and_on_a_homogeneous_counterexample():
    row = t3_circular_helix(planted("dif_1", lambda e: e + kF(s) * Derivative(B(s), (s, 2))))
    assert row["status"] == FAILED and step(row, "is exactly -2 k_F tau_F B'") == "NO"
    row = t3_circular_helix(counterexample=Rational(3, 2))  # B constant: the helix holds, so "fail" must be NO
    assert row["status"] == FAILED and step(row, "the full (a)-(f) fail") == "NO"
    row = t3_circular_helix(planted("dif_3", lambda e: e + Derivative(B(s), s) + tau(s) * kF(s)))
    assert step(row, "(dif_1), (dif_3) hold") == "NO"
    row = t3_circular_helix(planted("dif_1", lambda e: e + kF(s) * tau(s)))  # -2 k tau B' + k tau: B' = 1/2 is a root
    assert step(row, "its only root is B' = 0") == "NO"


def test_t4_fails_on_a_force_that_does_not_vanish():
    row = t4_free_standing(planted("F2_on_helix", lambda e: e + Matrix([M3 * kF(s), 0, 0])))
    assert row["status"] == FAILED and step(row, "is the zero vector") == "NO"


@pytest.mark.parametrize("replacement, words", [
    ((M3 - 3 * B(s) * tau(s)) * (tau(s) - 1), "one factor is tau_F'"),  # no tau_F' factor, only constant roots
    (Derivative(tau(s), s) * (tau(s) - s), "one factor is tau_F'"),  # a root that depends on s
    (Derivative(tau(s), s) * (M3 - 2 * B(s) * tau(s)), "factors as tau_F' (M3 - 3 B tau_F)"),
])
def test_t5_steps_fail_on_planted_faults(replacement, words):
    row = t5_homogeneous_lancret(planted("eq_B1", lambda e: replacement))
    assert row["status"] == FAILED and step(row, words) == "NO"


def test_t5_fails_when_eq_b2_does_not_hold_on_constant_torsion():
    row = t5_homogeneous_lancret(planted("eq_B2", lambda e: e + tau(s) ** 2))
    assert step(row, "constant tau_F and B satisfy (eq_B2)") == "NO"


GENERALIZED = {solution.name: solution for solution in paper_solutions()}["generalized helix"]


def test_a_straight_rod_with_varying_torsional_moment_breaks_only_f():
    wrong = Solution("straight rod, C k3 = M3 s", "", "straight", moment=M3 * s)
    components, vectors = check_solution(wrong)
    assert components["status"] == FAILED and vectors["status"] == FAILED
    from checks.solutions import component_residuals

    residuals = component_residuals(wrong)
    assert [is_zero(r).zero for r in residuals] == [True, True, True, True, True, False]


def test_directors_turning_at_the_wrong_rate_break_only_the_director_equations():
    wrong = Solution("generalized helix, xi' = 2 M3 / C - tau_F", "", "helix", GENERALIZED.curvature, GENERALIZED.torsion,
                     GENERALIZED.tension, M3, lancret_ratio=beta, twist_rate=2 * M3 / C(s) - GENERALIZED.torsion)
    from checks.solutions import vector_residuals

    residuals = vector_residuals(wrong)
    zero = [is_zero(r).zero for r in residuals]
    assert all(zero[:6]) and not all(zero[6:15])  # F' = 0 and M' = F x d3 hold; d_i' = k x d_i does not
    assert check_solution(wrong)[1]["status"] == FAILED


def test_a_solution_wrong_only_at_the_twentieth_digit_fails_the_integrated_check():
    nearly = Solution("generalized helix, k_F off by 1e-20", "", "helix", GENERALIZED.curvature * (1 + S(10) ** -20),
                      GENERALIZED.torsion, GENERALIZED.tension, M3, lancret_ratio=beta,
                      force_free=True, axial_moment=True)
    row = check_integrated(nearly)
    assert row["status"] == FAILED and 1e-24 < row["max_residual"] < 1e-15
    assert check_integrated(GENERALIZED)["status"] == VERIFIED


def test_the_numeric_layer_tells_every_point_from_one_point():
    first = Rational(random.Random(0).randint(5, 95), 40)  # the first point the layer samples (seed 0)
    verdict = numeric_layer(s - first)
    assert verdict.zero is False, verdict


def test_an_undecided_expression_is_reported_undecided_never_verified():
    from checks.solutions import UNDECIDED, verdict
    from sympy import cos

    nearly = sin(s) ** 2 + cos(s) ** 2 - 1 + S(10) ** -20  # 1e-20 against terms of size 1: neither zero nor not
    row = verdict("nearly zero", [nearly])
    assert row["status"] == UNDECIDED, row


def test_a_wrong_tension_fails_the_components():
    wrong = Solution("generalized helix with f3 = 1/100", "", "helix", GENERALIZED.curvature, GENERALIZED.torsion,
                     S(1) / 100, M3, lancret_ratio=beta)
    assert check_solution(wrong)[0]["status"] == FAILED
