"""Solutions and theorems: the paper's verify, deliberately wrong ones are reported failed."""
import json

import pytest
from sympy import Derivative, S, sin

from checks.solutions import FAILED, VERIFIED, Solution, check_integrated, check_solution, paper_solutions
from checks.theorems import check_theorems
from derive.model import B, K, M3, beta, kappa0, s, tau0
from rods.cli import main


@pytest.mark.parametrize("solution", paper_solutions(), ids=lambda sol: sol.name)
def test_paper_solutions_verify_in_components_and_vector_form(solution):
    for row in check_solution(solution) + [check_integrated(solution)]:
        assert row["status"] == VERIFIED, row


WRONG = [
    Solution("helix with k_F = beta M3 / B^2", "", "helix", beta * M3 / B(s) ** 2, M3 / B(s), S.Zero, M3,
             lancret_ratio=beta),
    Solution("circular helix on B = 1 + 0.1 sin(s/25 + 2)", "", "helix", kappa0, tau0,
             tau0 * (M3 - B(s) * tau0) + Derivative(B(s), (s, 2)), M3, 1 + sin(s / 25 + 2) / 10, kappa0 / tau0),
    Solution("ring on B = 1 + s^2/50", "", "planar", K, S.Zero, Derivative(B(s), (s, 2)), M3, 1 + s**2 / 50),
]


@pytest.mark.parametrize("solution", WRONG, ids=lambda sol: sol.name)
def test_deliberately_wrong_solutions_are_reported_failed(solution):
    components, vectors = check_solution(solution)
    assert components["status"] == FAILED and vectors["status"] == FAILED
    assert components["max_residual"] > 1e-6


def test_every_theorem_is_verified_and_states_what_was_checked():
    rows = {row["name"].split()[0]: row for row in check_theorems()}
    assert set(rows) == {"T1", "T2", "T3", "T4", "T5", "T6", "T7"}
    for row in rows.values():
        assert row["status"] == VERIFIED and "Checked:" in row["detail"] and "[NO]" not in row["detail"]
    assert "-2 k_F tau_F B'" in rows["T3"]["detail"]


def test_check_writes_the_sections_asked_for_to_the_json(tmp_path):
    target = tmp_path / "check.json"
    assert main(["check", "--theorems", "--beyond", "--json", str(target)]) == 0
    assert set(json.loads(target.read_text())) == {"theorems", "beyond"}



def test_the_inverse_design_row_verifies_the_family_and_fails_a_wrong_one():
    import dataclasses

    from derive.elastica import Fx, Fy, X, Y, v0
    from checks.solutions import (FAILED, VERIFIED, check_inverse_design, component_residuals, inverse_design,
                                  on_target_curve, verdict)
    from derive.model import kF, s

    assert check_inverse_design()["status"] == VERIFIED
    # (Fy -> -Fy would stay inside the family: the slip that leaves it adds F_y to B rather than to B k_F)
    wrong = dataclasses.replace(inverse_design(), stiffness=(v0 + Fx * Y(s) - Fy * X(s)) / kF(s) + Fy)
    assert verdict("wrong", [on_target_curve(r) for r in component_residuals(wrong)])["status"] == FAILED
