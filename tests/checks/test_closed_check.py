"""T7 (the closed rod's second variation and Michell's criterion) verifies, and each of its steps says NO on a planted fault."""
from sympy import Eq, sqrt

from checks.solutions import FAILED, VERIFIED
from checks.theorems import t7_closed_ring_stability
from derive import closed
from derive.jacobi import Fb
from derive.model import f3, s
from derive.registry import result as derived
from tests.checks.test_judges_fail import planted, step


def test_t7_verifies_every_step():
    row = t7_closed_ring_stability()
    assert row["status"] == VERIFIED and "[NO]" not in row["detail"] and "[?]" not in row["detail"]


def test_t7_refuses_a_lagrangian_without_the_closure_multiplier():
    force_term = derived("F").dot(derived("closed_directors")[:, 2])
    row = t7_closed_ring_stability(planted("closed_lagrangian", lambda e: e + force_term))
    assert row["status"] == FAILED and step(row, "multiplier of closure") == "NO"


def test_t7_refuses_a_wrong_multiplier_in_the_density():
    row = t7_closed_ring_stability(planted("closed_density_matrix", lambda e: e.subs({f3(s): 2 * f3(s), Fb(s): -Fb(s)})))
    assert row["status"] == FAILED and step(row, "rotation fixed in space") == "NO"


def test_t7_refuses_a_wrong_mode_threshold_and_a_wrong_michell_value():
    row = t7_closed_ring_stability(planted("closed_ring_thresholds", lambda e: Eq(e.lhs, closed.mode)))
    assert row["status"] == FAILED and step(row, "det H_k = 0") == "NO" and step(row, "positive definite") == "NO"
    row = t7_closed_ring_stability(planted("closed_michell", lambda e: Eq(e.lhs, sqrt(2))))
    assert row["status"] == FAILED and step(row, "free of C") == "NO"
