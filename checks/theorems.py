"""The paper's theorems, each stated and proved by computation on the derived equations.

Each theorem takes `result` (label -> derived object), the derivation's by default, so that the
tests can hand it a planted fault and see the step that must notice it say NO.
"""
from sympy import Derivative, Eq, Symbol, dsolve, expand, factor, solve

from derive.model import B, K, M3, f3, kF, kappa0, s, tau, tau0
from derive.registry import result as derived
from derive.rewrite import solve_linear

from .solutions import FAILED, UNDECIDED, VERIFIED, Solution, component_residuals
from .zero import all_zero


def _row(name, statement, checks, method):
    """Combine (description, ZeroTest-like verdict) pairs into one theorem row."""
    statuses = [ok for _, ok in checks]
    status = VERIFIED if all(x is True for x in statuses) else FAILED if any(x is False for x in statuses) else UNDECIDED
    detail = statement + " Checked: " + "; ".join(f"{what} [{'ok' if ok is True else 'NO' if ok is False else '?'}]"
                                                     for what, ok in checks)
    return {"name": name, "status": status, "method": method, "max_residual": None, "detail": detail}  # a proof, not a residual


def _identity(expr):
    return all_zero([expr]).zero


def t1_ring_exists_iff(result=derived):
    """T1: for M3 != 0 a planar ring exists iff B''' + K^2 B' = 0."""
    ring = {kF(s): K, tau(s): 0}
    tension = solve_linear(result("dif_2").subs(ring).doit(), f3(s))
    reduced = expand(result("dif_3").subs(ring).subs(f3(s), tension).doit())
    condition = B(s).diff(s, 3) + K**2 * B(s).diff(s)
    general = dsolve(Eq(condition, 0), B(s)).rhs
    constants = general.free_symbols - {s, K}
    ring_family = result("ring").rhs
    checks = [
        ("(dif_1) holds for every B on k_F = K, tau_F = 0", _identity(result("dif_1").subs(ring).doit())),
        ("(dif_2) fixes f3 = B''", _identity(tension - B(s).diff(s, 2))),
        ("with that f3, (dif_3) is exactly B''' + K^2 B' (necessity)", _identity(reduced - condition)),
        ("dsolve of B''' + K^2 B' = 0 has three constants", len(constants) == 3),
        ("(ring) satisfies it (sufficiency, with the full-equation check of the twisted ring)",
         _identity(condition.subs(B(s), ring_family).doit())),
    ]
    return _row("T1 ring iff B''' + K^2 B' = 0",
                "For M3 != 0, k_F = K, tau_F = 0 is an equilibrium iff B''' + K^2 B' = 0, i.e. B is of the form (ring).",
                checks, "symbolic")


def t2_ring_only_planar(result=derived):
    """T2: for M3 != 0 the ring is the only planar solution."""
    planar_1 = result("p1")
    solution = dsolve(expand(planar_1 / M3), kF(s))
    checks = [
        ("(dif_1) at tau_F = 0 is M3 k_F'", _identity(planar_1 - M3 * Derivative(kF(s), s))),
        ("M3 k_F' = 0 with M3 != 0 gives k_F constant (dsolve)", not solution.rhs.has(s)),
    ]
    return _row("T2 ring is the only planar", "For M3 != 0 a planar equilibrium has constant curvature.",
                checks, "symbolic")


def t3_circular_helix(result=derived, counterexample=1 + s / 10):
    """T3: a circular helix is an equilibrium iff B' = 0; its (dif_1) residual is -2 k_F tau_F B'."""
    helix = {kF(s): kappa0, tau(s): tau0}
    residual = result("dif_1").subs(helix).doit()
    constant_stiffness = Symbol("B_c", positive=True)
    homogeneous = {B(s): constant_stiffness}
    tension = solve_linear(result("dif_2").subs(helix).subs(homogeneous).doit(), f3(s))
    dif_3 = result("dif_3").subs(helix).subs(homogeneous).subs(f3(s), tension).doit()
    # f3 from (dif_2) on the counterexample's own B: the only freedom left to make the helix hold
    counter_tension = solve_linear(result("dif_2").subs(helix).subs(B(s), counterexample).doit(), f3(s))
    on_inhomogeneous = Solution(f"circular helix on B = {counterexample}", "", "helix", kappa0, tau0, counter_tension, M3,
                                counterexample, kappa0 / tau0)
    failing = all_zero(component_residuals(on_inhomogeneous)).zero is False
    homogeneous_helix = Solution("circular helix, homogeneous", "", "helix", kappa0, tau0, tension, M3,
                                 constant_stiffness, kappa0 / tau0)
    homogeneous_ok = all_zero(component_residuals(homogeneous_helix)).zero is True
    checks = [
        ("the residual of (dif_1) is exactly -2 k_F tau_F B'", _identity(residual + 2 * kappa0 * tau0 * B(s).diff(s))),
        ("with k_F, tau_F != 0 its only root is B' = 0 (necessity)",
         solve_linear(residual, Derivative(B(s), s)) == 0),
        ("B constant: (dif_1), (dif_3) hold with f3 = tau_F (M3 - B tau_F) from (dif_2)",
         _identity(residual.subs(homogeneous).doit()) is True and _identity(dif_3) is True),
        ("B constant: the full (a)-(f) hold (sufficiency)", homogeneous_ok),
        (f"B = {counterexample}: the full (a)-(f) fail", failing),
    ]
    return _row("T3 circular helix iff B' = 0",
                "k_F, tau_F constant and nonzero is an equilibrium iff B' = 0; (dif_1) leaves -2 k_F tau_F B'.",
                checks, "symbolic; numeric (50 digits) for the counterexample")


def t4_free_standing(result=derived):
    """T4: the helices of (sol1) are free standing."""
    checks = [("(F2) on (tf_1), (kf_1), (f3Zero) is the zero vector", all(x == 0 for x in result("F2_on_helix")))]
    return _row("T4 (sol1) helices are free", "On tau_F = M3/B, k_F = beta M3/B the force F vanishes "
                "(also checked as F = 0 in the lab frame among the solutions).", checks, "symbolic")


def t5_homogeneous_lancret(result=derived):
    """T5: on a homogeneous rod every Lancret helix of (eq_B1) is circular."""
    constant_stiffness = Symbol("B_c", positive=True)
    reduced = factor(result("eq_B1").subs(B(s), constant_stiffness).doit())
    factors = [f for f in reduced.as_ordered_factors() if f.has(tau(s))]
    derivative_factor = [f for f in factors if f == Derivative(tau(s), s)]
    others = [f for f in factors if f != Derivative(tau(s), s)]
    roots = [solve(f, tau(s)) for f in others]
    checks = [
        ("with B constant, (eq_B1) factors as tau_F' (M3 - 3 B tau_F)",
         _identity(reduced - Derivative(tau(s), s) * (M3 - 3 * constant_stiffness * tau(s)))),
        ("one factor is tau_F', the other vanishes only at the constant tau_F = M3/(3B)",
         len(derivative_factor) == 1 and all(len(r) == 1 and not r[0].has(s) for r in roots)),
        ("constant tau_F and B satisfy (eq_B2)", _identity(result("eq_B2").subs({B(s): constant_stiffness, tau(s): tau0}).doit())),
    ]
    return _row("T5 homogeneous Lancret is circular",
                "For constant B, every solution tau_F of (eq_B1) on an interval is constant (continuity joins the "
                "pieces where either factor vanishes), hence k_F = beta tau_F is constant and the helix circular. This uses (eq_B1) alone, not "
                "the paper's appeal to xi' = 0.", checks, "symbolic")


THEOREMS = (t1_ring_exists_iff, t2_ring_only_planar, t3_circular_helix, t4_free_standing, t5_homogeneous_lancret)


def check_theorems():
    return [theorem() for theorem in THEOREMS]
