"""The quantities a scene evaluates numerically, taken from the derivation's results.

Every derivative and every undefined function is replaced by a plain symbol named for what it is
(B'' -> bending_d2), so that the printed code holds no `Derivative` and works for any profile:
the caller passes B, B', B'', ... at its points.
"""
from dataclasses import dataclass

from sympy import Abs, Add, Derivative, Rational, Symbol, UnevaluatedExpr, expand, sin, sqrt
from sympy.codegen.cfunctions import hypot
from sympy.core.function import AppliedUndef

from .closed import mode
from .elastica import START_RATES, X, Y, Fx, Fy, v0
from .jacobi import Fb, Fn
from .model import A0, B, B0, C, C0, D, K, M3, beta, c, energy, f3, kF, kappa0, lam, s, s0, tau, tau0, theta, w
from .registry import result
from .rewrite import solve_linear

FUNCTION_NAMES = {B: "bending", C: "twisting", kF: "curvature", tau: "torsion", f3: "tension", w: "lancret_w",
                  Fn: "force_normal", Fb: "force_binormal", theta: "turning_angle", X: "position_x", Y: "position_y"}
SYMBOL_NAMES = {
    s: "s", M3: "torsional_moment", beta: "lancret_ratio", K: "ring_curvature", A0: "ring_a0",
    B0: "ring_b0", C0: "ring_c0", c: "moment_constant", kappa0: "helix_curvature", tau0: "helix_torsion",
    lam: "lancret_lambda", energy: "lancret_energy", D: "lancret_D", s0: "lancret_s0",
    Fx: "force_x", Fy: "force_y", v0: "moment_at_0", START_RATES[0]: "moment_d1_at_0", START_RATES[1]: "moment_d2_at_0",
    mode: "mode",
}


@dataclass(frozen=True)
class Kernel:
    name: str
    source: str  # the registry label(s) the expression comes from
    doc: str
    expr: object
    arguments: tuple  # Symbols, in call order
    degenerate: str = ""  # what happens where a denominator can vanish
    evaluation: object = None  # an equal form the printers use instead of expr, chosen for rounding

    @property
    def printed(self):
        return self.expr if self.evaluation is None else self.evaluation


def plain(expr):
    """Replace f(s), f(0) and d^n f/ds^n by the named symbols of FUNCTION_NAMES / SYMBOL_NAMES."""
    replacements = {}
    for derivative in expr.atoms(Derivative):
        if not isinstance(derivative.expr, AppliedUndef):
            raise ValueError(f"derivative of a compound expression left in {expr}: expand it first")
        name = FUNCTION_NAMES[derivative.expr.func]
        replacements[derivative] = Symbol(f"{name}_d{derivative.derivative_count}", real=True)
    expr = expr.subs(replacements)
    for applied in expr.atoms(AppliedUndef):
        name = FUNCTION_NAMES[applied.func]
        suffix = "" if applied.args == (s,) else "_at_" + str(applied.args[0])
        replacements[applied] = Symbol(name + suffix, real=True)
    expr = expr.subs(replacements).subs({k: Symbol(v, real=True) for k, v in SYMBOL_NAMES.items()})
    left = expr.atoms(AppliedUndef) | expr.atoms(Derivative)
    if left:
        raise ValueError(f"undefined functions survive into code: {left}")
    return expr


def _arguments(expr, order):
    names = sorted(str(x) for x in expr.free_symbols)
    unknown = set(names) - set(order)
    if unknown:
        raise ValueError(f"no argument order for {unknown}")
    return tuple(Symbol(name, real=True) for name in order if name in names)


ORDER = (
    "s", "bending", "bending_d1", "bending_d2", "bending_d3", "twisting", "curvature", "curvature_d1",
    "curvature_d2", "curvature_d3", "torsion", "torsion_d1", "torsion_d2", "torsion_d3", "force_normal", "force_binormal", "tension", "tension_d1", "bending_at_0", "curvature_at_0",
    "torsional_moment", "lancret_ratio", "moment_constant", "ring_curvature", "ring_a0", "ring_b0",
    "ring_c0", "helix_curvature", "helix_torsion", "lancret_w", "lancret_w_d1", "lancret_w_d2", "lancret_w_d3",
    "lancret_w_at_0", "lancret_lambda", "lancret_energy", "lancret_D", "lancret_s0", "branch_sign",
    "turning_angle", "position_x", "position_y", "force_x", "force_y", "moment_at_0", "moment_d1_at_0", "moment_d2_at_0",
    "mode",
)


def hypot_scaled(expr):
    """N / (P^2 + Q^2) written as (N / h) / h with h = hypot(P, Q): neither square can overflow or underflow."""
    numerator, denominator = expr.as_numer_denom()
    squares = Add.make_args(expand(denominator))
    if len(squares) != 2:
        raise ValueError(f"not a quotient by a sum of two squares: {expr}")
    legs = [sqrt(square).replace(Abs, lambda x: x) for square in squares]
    if any(leg ** 2 != square for leg, square in zip(legs, squares)):
        raise ValueError(f"not a sum of two squares: {denominator}")
    h = hypot(*legs)
    return UnevaluatedExpr(numerator / h) / h


def without_hypot(expr):
    """The evaluation form back in plain algebra (for checking it equals the derived expression)."""
    return expr.doit().replace(hypot, lambda x, y: sqrt(x ** 2 + y ** 2))


def kernel(name, source, doc, expr, degenerate="", stable=None):
    code = plain(expand(expr.doit()) if expr.has(Derivative) else expr)
    arguments = _arguments(code, ORDER)
    return Kernel(name, source, doc, code, arguments, degenerate, stable(code) if stable else None)


def kernels():
    """Every kernel, in a fixed order."""
    helix_torsion, helix_curvature = result("tf_1").rhs, result("kf_1").rhs
    axis_angle = result("helix_axis_angle").rhs
    force = result("F2")
    return (
        kernel("generalized_helix_curvature", "kf_1", "k_F = beta M3 / B on the generalized helix.",
               helix_curvature, "B must be positive; B = 0 gives an infinite curvature."),
        kernel("generalized_helix_curvature_d1", "kf_1", "k_F' on the generalized helix.",
               helix_curvature.diff(s), "B must be positive."),
        kernel("generalized_helix_curvature_d2", "kf_1", "k_F'' on the generalized helix.",
               helix_curvature.diff(s, 2), "B must be positive."),
        kernel("generalized_helix_torsion_d1", "tf_1", "tau_F' on the generalized helix.",
               helix_torsion.diff(s), "B must be positive."),
        kernel("generalized_helix_torsion", "tf_1", "tau_F = M3 / B on the generalized helix.",
               helix_torsion, "B must be positive; B = 0 gives an infinite torsion."),
        kernel("generalized_helix_turning_rate", "kf_1, helix_axis_angle",
               "theta' = k_F / sin(alpha): rate at which the tangent turns about the helix axis.",
               expand(helix_curvature / sin(axis_angle)), "B must be positive."),
        kernel("axis_angle", "helix_axis_angle", "alpha = atan(beta): angle between tangent and helix axis.",
               axis_angle),
        kernel("initial_radius", "X0", "x(0) = k_F(0) B(0)^2 / (M3^2 + k_F(0)^2 B(0)^2), "
               "evaluated as (k_F(0) B(0)^2 / h) / h with h = hypot(M3, k_F(0) B(0)).",
               result("X0").rhs,
               "The denominator vanishes only when M3 = 0 and k_F(0) B(0) = 0 (a straight rod): "
               "then the radius is undefined and the value is nan.", stable=hypot_scaled),
        kernel("lancret_ratio_of", "lan2", "beta = k_F / tau_F.",
               solve_linear(result("lan2").lhs - result("lan2").rhs, beta),
               "tau_F = 0 (a planar curve) gives an infinite ratio, +-inf by the sign of k_F."),
        kernel("twist_density", "k3", "k3 = M3 / C.", result("k3").rhs,
               "C must be positive; C = 0 gives an infinite twist density."),
        kernel("twist_rate", "twist_rate", "xi' = M3 / C - tau_F: turning of the directors against the Frenet frame.",
               result("twist_rate").rhs, "C must be positive."),
        kernel("planar_curvature", "solk_F", "k_F = c / B on the non-twisted planar branch.",
               result("solk_F").rhs, "B must be positive."),
        kernel("planar_curvature_d1", "solk_F", "k_F' on the non-twisted planar branch.",
               result("solk_F").rhs.diff(s), "B must be positive."),
        kernel("planar_curvature_d2", "solk_F", "k_F'' on the non-twisted planar branch.",
               result("solk_F").rhs.diff(s, 2), "B must be positive."),
        kernel("ring_stiffness", "ring", "B(s) of a ring of curvature K.", result("ring").rhs,
               "K must be positive; C0 / K^2 is infinite at K = 0."),
        kernel("ring_stiffness_d1", "ring", "B'(s) of a ring.", result("ring").rhs.diff(s)),
        kernel("ring_stiffness_d2", "ring", "Second derivative of B(s) of a ring.", result("ring").rhs.diff(s, 2)),
        kernel("ring_tension", "f3per", "f3 of the non-twisted ring.", result("f3per").rhs),
        kernel("ring_tension_d1", "f3per", "f3' of the non-twisted ring.", result("f3per").rhs.diff(s)),
        kernel("planar_tension", "f3", "f3 = (B k_F)'' / k_F on a planar curve.", result("f3").rhs,
               "k_F must be nonzero: a straight piece leaves f3 undetermined by (f3)."),
        kernel("helical_tension", "f3_2", "f3 = (B tau_F)'' / tau_F + tau_F (M3 - B tau_F) on a Lancret helix.",
               result("f3_2").rhs, "tau_F must be nonzero."),
        kernel("helical_tension_d1", "f3_2", "f3' on a Lancret helix, from (f3_2).",
               result("f3_2").rhs.diff(s), "tau_F must be nonzero."),
        kernel("force_normal", "F2", "F . n = -(B k_F)'.", force[0]),
        kernel("force_binormal", "F2", "F . b = k_F (M3 - B tau_F).", force[1]),
        kernel("residual_dif_1", "dif_1", "Left side of (dif_1).", result("dif_1")),
        kernel("residual_dif_2", "dif_2", "Left side of (dif_2).", result("dif_2")),
        kernel("residual_dif_3", "dif_3", "Left side of (dif_3).", result("dif_3")),
        kernel("circular_helix_residual", "Blinha", "(dif_1) on a circular helix: -2 k_F tau_F B'.",
               result("Blinha")),
        *lancret_kernels(),
        *elastica_kernels(),
        *helix_design_kernels(),
        *jacobi_kernels(),
        *closed_kernels(),
    )


def helix_design_kernels():
    """B of a target generalized helix (inverse_helix_*), in tau_F and its derivatives (q = tau_F^(-1/2))."""
    from .inverse import q

    free = result("inverse_helix_free").rhs
    lancret_b = result("inverse_helix_stiffness").rhs.subs(q(s), tau(s) ** Rational(-1, 2))
    energy_relation = result("inverse_helix_energy")
    residual = (energy_relation.lhs - energy_relation.rhs).subs(q(s), tau(s) ** Rational(-1, 2))
    found = [kernel("inverse_helix_free_stiffness", "inverse_helix_free", "B = M3 / tau_F on the free-standing branch.",
                    free, "tau_F must be nonzero.")]
    found += [kernel(f"inverse_helix_free_stiffness_d{n}", "inverse_helix_free", f"Derivative {n} of B = M3 / tau_F.",
                     free.diff(s, n), "tau_F must be nonzero.") for n in (1, 2, 3)]
    found.append(kernel("inverse_helix_lancret_stiffness", "inverse_helix_stiffness",
                        "B = M3 q^2 - q^3 / sqrt(lambda), q = tau_F^(-1/2), on the Lancret branch.", lancret_b,
                        "tau_F must be positive."))
    found += [kernel(f"inverse_helix_lancret_stiffness_d{n}", "inverse_helix_stiffness",
                     f"Derivative {n} of B on the Lancret branch.", expand(lancret_b.diff(s, n)), "tau_F must be positive.")
              for n in (1, 2, 3)]
    found.append(kernel("inverse_helix_energy_residual", "inverse_helix_energy",
                        "q^2 q'^2 - 2 E lambda q^2 - D lambda^(3/2) q + 1 + beta^2 with q = tau_F^(-1/2): zero on the family.",
                        expand(residual.doit()), "tau_F must be positive."))
    return found


def elastica_kernels():
    """The planar M3 = 0 equilibrium forward (elastica_angle, elastica_tension) and backwards (inverse_*)."""
    angle = result("elastica_angle")
    return (
        kernel("elastica_moment_rate", "elastica_angle", "v' = (B theta')' = F_x sin(theta) - F_y cos(theta).", angle.rhs),
        kernel("elastica_tension", "elastica_tension", "f3 = F . t = F_x cos(theta) + F_y sin(theta).",
               result("elastica_tension").rhs),
        kernel("inverse_stiffness", "inverse_stiffness", "B = (v0 + F_x Y - F_y X) / k_F along a target curve.",
               result("inverse_stiffness").rhs, "k_F must be nonzero: B = v / k_F."),
        kernel("inverse_force_x", "inverse_force_x", "F_x = v''(0) / k_F(0), along the start's tangent.",
               result("inverse_force_x").rhs, "k_F(0) must be nonzero."),
        kernel("inverse_force_y", "inverse_force_y", "F_y = -v'(0), along the start's normal.", result("inverse_force_y").rhs),
    )


def jacobi_kernels():
    """The coefficient matrices of the Jacobi equations Y' = A Y, in the Frenet frame (jac_frenet, jac_straight)."""
    return (
        kernel("jacobi_matrix", "jac_frenet", "A(s) of Y' = A Y, Y = (w, delta x, delta F, delta M) on (n, b, t): (12, 12).",
               result("jac_frenet"), "B and C must be positive."),
        kernel("jacobi_matrix_straight", "jac_straight",
               "A(s) on a straight rod, without delta x . t and delta F . t: (10, 10).", result("jac_straight"),
               "B and C must be positive."),
    )


def closed_kernels():
    """The second variation of a closed rod on the Frenet frame (closed_density_matrix) and the ring's mode thresholds."""
    return (
        kernel("closed_density_matrix", "closed_density_matrix",
               "H(s) of q = z^T H z, z = (u, u'), u = w on (n, b, t): the second variation of a closed rod, (6, 6).",
               result("closed_density_matrix"), "B and C must be positive for the form to be bounded below."),
        kernel("ring_mode_threshold", "closed_ring_thresholds",
               "M3 R / B at which mode k of the homogeneous twisted ring loses stability: sqrt(k^2 - 1), any C.",
               result("closed_ring_thresholds").rhs, "Defined for |k| >= 1; modes 0 and +-1 meet the closure constraint."),
    )


def lancret_kernels():
    """The branch off (sol1) (labels lancret_*): w on the D = 0 closed form, then B, tau_F, f3 from w."""
    branch_sign = Symbol("branch_sign", real=True)
    closed = branch_sign * sqrt(result("lancret_closed_form").rhs)
    stiffness, torsion = result("lancret_B_of_w").rhs, result("lancret_torsion_of_w").rhs
    curvature = result("lan2").rhs.subs(tau(s), torsion)
    tension = result("lancret_force")[2]
    axis_angle = result("helix_axis_angle").rhs
    magnitude = sqrt(result("lancret_force_magnitude").rhs)
    found = [kernel("lancret_w", "lancret_closed_form", "w = +-sqrt((1 + beta^2)/(2 E lambda^2) + 2E (s - s0)^2) (D = 0).",
                    closed, "E must be positive; branch_sign is +1 (0 < w, the inner branch) or -1.")]
    found += [kernel(f"lancret_w_d{n}", "lancret_closed_form", f"Derivative {n} of w on the D = 0 closed form.",
                     closed.diff(s, n), "E must be positive.") for n in (1, 2, 3)]
    found.append(kernel("lancret_stiffness", "lancret_B_of_w", "B = lambda (M3 - w) w^2.", stiffness))
    found += [kernel(f"lancret_stiffness_d{n}", "lancret_B_of_w", f"Derivative {n} of B = lambda (M3 - w) w^2.",
                     stiffness.diff(s, n)) for n in (1, 2, 3)]
    found.append(kernel("lancret_torsion", "lancret_torsion_of_w", "tau_F = 1 / (lambda w^2).", torsion,
                        "w = 0 gives an infinite torsion; on the D = 0 closed form |w| >= its turning point."))
    found += [kernel(f"lancret_torsion_d{n}", "lancret_torsion_of_w", f"Derivative {n} of tau_F = 1 / (lambda w^2).",
                     torsion.diff(s, n), "w must be nonzero.") for n in (1, 2, 3)]
    found.append(kernel("lancret_curvature", "lan2, lancret_torsion_of_w", "k_F = beta tau_F = beta / (lambda w^2).",
                        curvature, "w must be nonzero."))
    found += [kernel(f"lancret_curvature_d{n}", "lan2, lancret_torsion_of_w", f"Derivative {n} of k_F = beta / (lambda w^2).",
                     curvature.diff(s, n), "w must be nonzero.") for n in (1, 2)]
    found.append(kernel("lancret_turning_rate", "lan2, lancret_torsion_of_w, helix_axis_angle",
                        "theta' = k_F / sin(alpha) on the branch.", expand(curvature / sin(axis_angle)), "w must be nonzero."))
    found.append(kernel("lancret_tension", "lancret_force", "f3 = 1/(lambda w) - lambda w^2 w''.", tension,
                        "w must be nonzero."))
    found.append(kernel("lancret_tension_d1", "lancret_force", "f3' on the branch.", tension.diff(s), "w must be nonzero."))
    found.append(kernel("lancret_initial_radius", "lancret_initial_radius",
                        "x(0) = k_F(0) / (k_F(0)^2 + tau_F(0)^2) with tau_F(0) = 1 / (lambda w(0)^2).",
                        result("lancret_initial_radius").rhs, "k_F(0) = 0 and w(0) infinite: undefined."))
    found.append(kernel("lancret_half_width", "lancret_admissible",
                        "h: on the inner branch B > 0 exactly for |s - s0| < h (D = 0).", result("lancret_admissible").rhs,
                        "2 E lambda^2 M3^2 < 1 + beta^2: no inner branch (nan)."))
    found.append(kernel("lancret_force_magnitude", "lancret_force_magnitude", "|F| = sqrt(2 E beta^2 + lambda^2 D^2 / 4).",
                        magnitude))
    return found
