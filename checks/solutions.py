"""Closed-form solutions checked where it matters: in the full component equations (a)-(f) and,
separately, in the vector equations with an explicit director frame."""
from dataclasses import dataclass
from functools import lru_cache

import mpmath
from sympy import Derivative, Matrix, S, Symbol, cos, lambdify, sin, sqrt
from sympy.core.function import AppliedUndef

from derive.model import A0, B, B0, C, C0, K, M3, beta, c, energy, f1, f2, f3, k1, k2, k3, kF, lam, s, s0, tau, theta, w, xi
from derive.registry import result
from derive.rewrite import solve_linear

from .frames import LAB_Z, apply_rates, helix_frame, planar_frame, rates
from .zero import all_zero

VERIFIED, FAILED, UNDECIDED = "verified", "failed", "undecided"


@dataclass(frozen=True)
class Solution:
    """A candidate equilibrium: curvature, torsion and tension as functions of s."""
    name: str
    description: str
    kind: str  # "planar", "helix" or "straight"
    curvature: object = S.Zero
    torsion: object = S.Zero
    tension: object = S.Zero
    moment: object = M3
    stiffness: object = None  # an expression for B(s), or None for an arbitrary B
    lancret_ratio: object = None
    force_free: bool = False
    axial_moment: bool = False
    twist_rate: object = None  # xi' of the directors; None: M3 / C - tau_F, as (f) requires
    concrete: tuple = None  # ((symbol, value), ...) for the integrated check, where the defaults do not fit


def paper_solutions():
    """The closed-form solutions of the paper, with every formula taken from the derivation."""
    ring_stiffness, ring_tension = result("ring").rhs, result("f3per").rhs
    return (
        Solution("twisted ring", "k_F = K, tau_F = 0, M3 != 0, B from (ring), f3 from (f3per), any C",
                 "planar", K, S.Zero, ring_tension, M3, ring_stiffness),
        Solution("non-twisted ring", "as the twisted ring with M3 = 0", "planar", K, S.Zero, ring_tension,
                 S.Zero, ring_stiffness),
        Solution("non-twisted planar k_F = c/B", "(solk_F) with f3 = 0 and M3 = 0, any B and C", "planar",
                 result("solk_F").rhs, S.Zero, result("solk_F_tension").rhs, S.Zero, force_free=True),
        Solution("straight twisted rod", "k1 = k2 = 0, k3 = M3/C from (k3), F = 0", "straight",
                 force_free=True, axial_moment=True),
        Solution("generalized helix", "(tf_1), (kf_1), (f3Zero): tau_F = M3/B, k_F = beta M3/B, any B and C",
                 "helix", result("kf_1").rhs, result("tf_1").rhs, result("f3Zero").rhs, M3,
                 lancret_ratio=beta, force_free=True, axial_moment=True),
    )


def lancret_nonfree():
    """The branch off (sol1) at D = 0, w = +sqrt of (lancret_closed_form): B, tau_F, f3 from the derivation."""
    root = sqrt(result("lancret_closed_form").rhs)
    on_branch = lambda expr: expr.subs(w(s), root).doit()
    torsion = on_branch(result("lancret_torsion_of_w").rhs)
    return Solution("lancret-nonfree", "(lancret_B_of_w), (lancret_torsion_of_w) on (lancret_closed_form), "
                    "k_F = beta tau_F, f3 from (lancret_force); B comes with the branch",
                    "helix", beta * torsion, torsion, on_branch(result("lancret_force")[2]), M3,
                    on_branch(result("lancret_B_of_w").rhs), beta,
                    concrete=((lam, S(10)), (energy, S(1) / 20), (s0, S(2)), (beta, S(1)), (M3, S(1))))


def lancret_any_D():
    """The same branch with w an unknown function: its residuals vanish once (lancret_first_integral) holds."""
    torsion = result("lancret_torsion_of_w").rhs
    return Solution("lancret-nonfree, any D", "w(s) any solution of (lancret_first_integral)", "helix",
                    beta * torsion, torsion, result("lancret_force")[2], M3, result("lancret_B_of_w").rhs, beta)


def on_first_integral(expr, highest=5):
    """Every derivative of w above the first replaced through (lancret_first_integral): only w, w' remain."""
    law = result("lancret_first_integral")
    second = solve_linear(law.lhs - law.rhs, Derivative(w(s), (s, 2)))
    values = {2: second}
    for order in range(3, highest + 1):
        values[order] = values[order - 1].diff(s).subs(Derivative(w(s), (s, 2)), second)
    for order in range(highest, 1, -1):
        expr = expr.subs(Derivative(w(s), (s, order)), values[order])
    return expr


def inverse_design():
    """The family (inverse_stiffness) for any target k_F(s): M3 = 0, tau_F = 0, f3 from (elastica_force)."""
    return Solution("inverse design", "(inverse_stiffness) B = (v0 + F_x Y - F_y X) / k_F for any k_F, f3 = v''/k_F "
                    "from (elastica_force), M3 = 0", "planar", kF(s), S.Zero, result("elastica_force")[2], S.Zero,
                    result("inverse_stiffness").rhs)


def on_target_curve(expr, rounds=6):
    """X' = cos(theta), Y' = sin(theta), theta' = k_F (the target's own position and turning) until none is left."""
    from derive.elastica import X, Y

    geometry = {Derivative(X(s), s): cos(theta(s)), Derivative(Y(s), s): sin(theta(s)), Derivative(theta(s), s): kF(s)}
    for _ in range(rounds):
        expr = expr.doit().subs(geometry)
    if expr.has(Derivative(X(s), s)) or expr.has(Derivative(Y(s), s)):
        raise ValueError("derivatives of the target's position survive")
    return expr


def check_inverse_design():
    """(a)-(f) on the designed stiffness, the target k_F left arbitrary."""
    solution = inverse_design()
    row = verdict(f"{solution.name}: (a)-(f)", [on_target_curve(r) for r in component_residuals(solution)])
    row["detail"] = solution.description + "; k_F, X, Y, theta unknown, related by the target's geometry"
    return row


def beyond_paper_solutions():
    return (lancret_nonfree(),)


def _fields(solution):
    """Twist and force components of the solution in the director basis."""
    stiffness = {B(s): solution.stiffness} if solution.stiffness is not None else {}
    if solution.kind == "straight":
        twist = [S.Zero, S.Zero, result("k3").rhs]
        force = [S.Zero, S.Zero, S.Zero]
    else:
        frenet = {kF(s): solution.curvature, tau(s): solution.torsion}
        twist = [solution.curvature * sin(xi(s)), solution.curvature * cos(xi(s)), solution.moment / C(s)]
        force = [result(label).rhs.subs(frenet) for label in ("f1r", "f2r")] + [S(solution.tension)]
    twist = [x.subs(M3, solution.moment).subs(stiffness) for x in twist]
    force = [x.subs(M3, solution.moment).subs(stiffness).doit() for x in force]
    return twist, force


def _angle_rates(solution):
    curvature = solution.curvature.subs(B(s), solution.stiffness) if solution.stiffness is not None else solution.curvature
    torsion = solution.torsion.subs(B(s), solution.stiffness) if solution.stiffness is not None else solution.torsion
    angle_rates = rates(curvature, torsion, solution.kind, solution.lancret_ratio)
    if solution.twist_rate is not None:
        angle_rates[xi] = solution.twist_rate
    return {angle: rate.subs(M3, solution.moment) for angle, rate in angle_rates.items()}


@lru_cache(maxsize=64)
def component_residuals(solution):
    """(a)-(f) of the derivation with the solution substituted."""
    twist, force = _fields(solution)
    unknowns = {k1(s): twist[0], k2(s): twist[1], k3(s): twist[2], f1(s): force[0], f2(s): force[1], f3(s): force[2]}
    stiffness = {B(s): solution.stiffness} if solution.stiffness is not None else {}
    residuals = []
    for label in "abcdef":
        expr = result(label).subs(unknowns).subs(stiffness).subs(M3, solution.moment).doit()
        residuals.append(apply_rates(expr, _angle_rates(solution)).doit())
    return residuals


def director_frame(solution):
    """d1, d2, d3 in the lab: the Frenet frame turned by xi about t (def_xi)."""
    if solution.kind == "straight":
        return (Matrix([cos(theta(s)), sin(theta(s)), 0]), Matrix([-sin(theta(s)), cos(theta(s)), 0]), LAB_Z)
    if solution.kind == "helix":
        tangent, normal, binormal = helix_frame(solution.lancret_ratio)
    else:
        tangent, normal, binormal = planar_frame()
    d1 = cos(xi(s)) * normal + sin(xi(s)) * binormal
    d2 = -sin(xi(s)) * normal + cos(xi(s)) * binormal
    return d1, d2, tangent


@lru_cache(maxsize=64)
def vector_residuals(solution):
    """F', M' - F x d3, d_i' - k x d_i in the lab (and F, M x z, M' where the solution claims them)."""
    directors = director_frame(solution)
    twist, force = _fields(solution)
    stiffness = solution.stiffness if solution.stiffness is not None else B(s)
    lab = lambda comps: sum((x * d for x, d in zip(comps, directors)), Matrix([0, 0, 0]))
    k_lab = lab(twist)
    force_lab = lab(force)
    moment_lab = lab([stiffness * twist[0], stiffness * twist[1], C(s) * twist[2]])
    angle_rates = _angle_rates(solution)
    derivative = lambda v: apply_rates(v.diff(s), angle_rates).doit()
    residuals = list(derivative(force_lab)) + list(derivative(moment_lab) - force_lab.cross(directors[2]))
    for d in directors:
        residuals += list(derivative(d) - k_lab.cross(d))
    if solution.force_free:
        residuals += list(force_lab)
    if solution.axial_moment:
        residuals += list(moment_lab.cross(LAB_Z))
    return [r.subs(M3, solution.moment) for r in residuals]


def verdict(name, residuals, extra_method=""):
    test = all_zero(residuals)
    status = {True: VERIFIED, False: FAILED, None: UNDECIDED}[test.zero]
    method = test.method if test.method.startswith("numeric") else f"symbolic ({test.method})"
    return {"name": name, "status": status, "method": method + extra_method,
            "max_residual": float(test.residual), "detail": "", "residuals": len(residuals)}


def check_solution(solution):
    """Two verdicts: the full components (a)-(f), and the vector equations in the lab."""
    components = verdict(f"{solution.name}: (a)-(f)", component_residuals(solution))
    components["detail"] = solution.description + "; f1, f2 from (f1r), (f2r)"
    vectors = verdict(f"{solution.name}: vector form", vector_residuals(solution))
    claims = ["F' = 0", "M' = F x d3", "d_i' = k x d_i"]
    claims += ["F = 0"] if solution.force_free else []
    claims += ["M parallel to the axis"] if solution.axial_moment else []
    vectors["detail"] = "explicit lab frame: " + ", ".join(claims)
    return [components, vectors]


def check_any_D():
    """The branch for every D: (a)-(f) with w unknown, reduced by (lancret_first_integral)."""
    solution = lancret_any_D()
    row = verdict(f"{solution.name}: (a)-(f)", [on_first_integral(r) for r in component_residuals(solution)])
    row["detail"] = solution.description + "; w'' and higher eliminated, then w, w' arbitrary"
    return row


def check_solutions(solutions=None):
    rows = []
    for solution in solutions or paper_solutions() + beyond_paper_solutions():
        rows.extend(check_solution(solution))
        rows.append(check_integrated(solution))
    if solutions is None:
        rows.append(check_any_D())
        rows.append(check_inverse_design())
    return rows


def numeric_residuals(solution, bending, twisting=None, constants=None, points=(0.5, 1.7, 3.1, 4.6), digits=30,
                      vector=False):
    """Largest |residual| of (a)-(f) (or the vector form) for concrete B(s), C(s) at 30 digits.

    The angles are integrated: xi(s) = int_0^s (M3/C - tau_F), theta(s) = int_0^s theta'.
    """
    twisting = twisting if twisting is not None else 1 + s / 10
    constants = dict(constants or {})
    residuals = vector_residuals(solution) if vector else component_residuals(solution)
    concrete = {B(s): bending, C(s): twisting}
    angle_symbols = {xi(s): Symbol("xi_value"), theta(s): Symbol("theta_value")}
    rates_ = {angle: rate.subs(B(s), bending).subs(C(s), twisting).subs(constants).doit()
              for angle, rate in _angle_rates(solution).items()}
    worst = mpmath.mpf(0)
    with mpmath.workdps(digits):
        rate_functions = {angle: lambdify(s, rate, "mpmath") for angle, rate in rates_.items()}
        for residual in residuals:
            expr = residual.subs(concrete).doit().subs(constants).subs(angle_symbols)
            if expr.atoms(AppliedUndef) or expr.atoms(Derivative):
                raise ValueError(f"residual still holds unknown functions: {expr.atoms(AppliedUndef)}")
            evaluate = lambdify((s, Symbol("xi_value"), Symbol("theta_value")), expr, "mpmath")
            for point in points:
                point = mpmath.mpf(point)
                angles = [mpmath.quad(rate_functions[angle], [0, point]) for angle in (xi, theta)]
                worst = max(worst, abs(evaluate(point, *angles)))
    return worst


def _concrete_case(solution):
    """A concrete profile and parameters on which to integrate the frame of each solution."""
    fig2c = 1 + sin(s / 25 + 2) / 10
    twisting = 1 + s / 10
    if solution.concrete is not None:
        values = dict(solution.concrete)
        return solution.stiffness.subs(values), twisting, values
    if solution.stiffness is not None:  # the rings: B from (ring) with K = 1/2
        values = {K: S(1) / 2, A0: S(1) / 10, B0: S(1) / 20, C0: S(1) / 4}
        return solution.stiffness.subs(values), twisting, {**values, M3: S(1) / 20}
    return fig2c, twisting, {M3: S(1) / 20, beta: S(24) / 5, c: S(6) / 25}


def check_integrated(solution, digits=30):
    """The vector equations at `digits` digits on a concrete profile, angles integrated by quadrature."""
    bending, twisting, values = _concrete_case(solution)
    worst = numeric_residuals(solution, bending, twisting, values, digits=digits, vector=True)
    threshold = 5 - digits
    status = VERIFIED if worst < mpmath.mpf(10) ** threshold else FAILED
    return {"name": f"{solution.name}: integrated frame", "status": status,
            "method": f"numeric ({digits} digits, 4 points, xi and theta by quadrature)",
            "max_residual": float(worst), "detail": f"vector form with B = {bending}, C = {twisting}",
            "residuals": len(vector_residuals(solution)), "threshold": f"1e{threshold}"}
