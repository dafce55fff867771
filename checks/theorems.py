"""The paper's theorems, each stated and proved by computation on the derived equations.

Each theorem takes `result` (label -> derived object), the derivation's by default, so that the
tests can hand it a planted fault and see the step that must notice it say NO.
"""
from sympy import Derivative, Eq, Symbol, cancel, dsolve, expand, factor, fraction, solve, together

from derive.model import B, K, M3, f3, kF, kappa0, lam, s, tau, tau0, u, w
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
    return {"name": name, "status": status, "method": method, "max_residual": None, "detail": detail,  # a proof, not a residual
            "residuals": len(checks)}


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


def t6_lancret_branches(result=derived):
    """T6: every Lancret equilibrium lies on (sol1) or on the branch B = lambda u (M3 - u)^2."""
    u_, w_ = u(s), w(s)
    on_u = result("eq_B1").subs(tau(s), u_ / B(s)).doit()
    separation = result("lancret_separation")
    stiffness, torsion = result("lancret_B_of_w").rhs, result("lancret_torsion_of_w").rhs
    ode, first, energy_law = result("lancret_w_ode"), result("lancret_first_integral"), result("lancret_energy")
    on_branch = result("eq_B2").subs(tau(s), torsion).subs(B(s), stiffness).doit()
    numerator, denominator = fraction(together(expand(on_branch)))
    ratio = cancel(expand(numerator) / expand(ode))
    slope = Derivative(w_, s)
    checks = [
        ("(eq_B1) with tau_F = u/B is B' u (M3 - u) = B u' (M3 - 3u): linear in B', so B'/B is (lancret_separation)",
         _identity(expand(on_u * B(s) ** 2) + (Derivative(B(s), s) * u_ * (M3 - u_) - B(s) * Derivative(u_, s) * (M3 - 3 * u_)))),
        ("(lancret_separation) holds for every u on B = lambda u (M3 - u)^2",
         _identity(together(separation.lhs.subs(B(s), result("lancret_B").rhs).doit() - separation.rhs))),
        ("(eq_B2) on that B and tau_F is (lancret_w_ode) times a factor free of derivatives",
         not ratio.has(Derivative) and ratio != 0 and not denominator.has(Derivative)),
        ("(lancret_first_integral) differentiates back to (lancret_w_ode) / (lambda^2 w^2)",
         _identity(first.lhs.diff(s) - ode / (lam**2 * w_**2))),
        ("(lancret_energy) differentiates back to (lancret_first_integral) times 2 w' / w^2",
         _identity(2 * slope * Derivative(w_, (s, 2)) - energy_law.rhs.diff(s) - 2 * slope / w_**2 * (first.lhs - first.rhs))),
        ("on u' = 0 (sol1), (eq_B1) leaves tau_F' (M3 - B tau_F): tau_F = M3/B, or tau_F and B constant",
         _identity(result("aux5") - Derivative(tau(s), s) * (M3 - B(s) * tau(s)))),
    ]
    return _row("T6 two Lancret branches",
                "On an interval where beta != 0 and u = B tau_F avoids 0 and M3: if u' = 0 throughout, the helix is on "
                "(sol1) (tau_F = M3/B, free standing; or tau_F, B constant); where u' != 0, B = lambda u (M3 - u)^2 and "
                "w = M3 - u solves (lancret_w_ode), whose solutions are those of (lancret_energy) for some E, D. How "
                "pieces join where u' vanishes at isolated points is not covered.", checks, "symbolic")


def t7_closed_ring_stability(result=derived):
    """T7: the second variation of a closed rod has the zero modes of its symmetries, and the twisted
    homogeneous ring is stable iff M3 R / B < sqrt(3) (Michell), whatever C."""
    from sympy import Matrix, Rational, sqrt, zeros

    from derive import closed
    from derive.jacobi import Fb, Fn

    density = result("closed_density_matrix")
    lagrangian = result("closed_lagrangian")
    try:
        closed.closed_stationarity(lagrangian, result("kir1_c"), result("kir1_b"))
        stationary = True
    except ValueError:
        stationary = False
    operator = closed.closed_jacobi_operator(density)
    try:
        rigid = closed.closed_rigid_modes(operator, result("closed_constraint"), result("frenet_rotation"))
        force = Matrix([Fn(s), Fb(s), f3(s)])
        rigid_ok = expand(rigid - Matrix([0, 0, 1]).cross(closed.u.cross(force))) == zeros(3, 1)
    except ValueError:
        rigid_ok = False
    try:
        spin_ok = closed.closed_spin_mode(operator, result("closed_constraint"), density, result("frenet_rotation")) == zeros(3, 1)
    except ValueError:
        spin_ok = False
    modes = result("closed_ring_modes").subs({K: 1, closed.Bh: 1})
    threshold = result("closed_ring_thresholds").rhs
    singular, sides = [], []
    for k in (2, 3, 4):
        m = threshold.subs(closed.mode, k)
        for c in (Rational(1, 3), Rational(3, 2), 5):
            at = modes.subs({closed.mode: k, closed.Ch: c})
            singular.append(_identity(at.subs(M3, m).det()))
            sides.append(at.subs(M3, m * Rational(99, 100)).is_positive_definite is True
                         and at.subs(M3, m * Rational(101, 100)).is_positive_definite is False)
    constraint = result("closed_ring_constraint")
    checks = [
        ("the first variation of W - F . d3 is minus (kir1_b): F is the multiplier of closure", stationary),
        ("the w' w' block of H is the Legendre matrix diag(B, B, C)", density[3:, 3:] == result("jac_legendre")),
        ("a rotation fixed in space gives J u = t x (u x F), the closure gradient (zero mode)", rigid_ok),
        ("the spin u = c t gives q = 0 and J u = 0 (zero mode)", spin_ok),
        ("ring modes |k| >= 2 meet no constraint, k = 0, 1 do",
         all(constraint.subs(closed.mode, k) == zeros(3, 3) for k in (2, 3, 5))
         and all(constraint.subs(closed.mode, k) != zeros(3, 3) for k in (0, 1))),
        ("det H_k = 0 at M3 R / B = m_k for k = 2, 3, 4 and C = 1/3, 3/2, 5", all(x is True for x in singular)),
        ("H_k positive definite 1% below m_k and not 1% above", all(sides)),
        ("m_k is free of C and its smallest value over k >= 2 is sqrt(3)",
         not threshold.has(closed.Ch) and result("closed_michell").rhs == sqrt(3)
         and all(threshold.subs(closed.mode, k) > sqrt(3) for k in (3, 4, 10))),
    ]
    return _row("T7 closed ring: Michell sqrt(3)",
                "The second variation of a closed rod under frame rotations, with F the multiplier of closure, "
                "has the rigid rotations and the spin as zero modes; the homogeneous twisted ring is stable iff "
                "M3 R / B < sqrt(3), whatever C.", checks, "symbolic")


THEOREMS = (t1_ring_exists_iff, t2_ring_only_planar, t3_circular_helix, t4_free_standing, t5_homogeneous_lancret,
            t6_lancret_branches, t7_closed_ring_stability)


def check_theorems():
    return [theorem() for theorem in THEOREMS]
