"""The other Lancret branch: (eq_B1) and (eq_B2) with (B tau_F)' != 0 (labels of our own).

The paper solves the pair only on (sol1), (B tau_F)' = 0, the free-standing helix. Off it, with
u = B tau_F, (eq_B1) separates and fixes B = lambda u (M3 - u)^2; with w = M3 - u, (eq_B2) becomes
one third-order equation for w, which integrates twice to an energy relation and, for D = 0, to a
closed form. The force of this family does not vanish.
"""
from sympy import (Derivative, Eq, Function, Integral, Matrix, Symbol, apart, collect, dsolve, exp, expand, factor,
                   fraction, integrate, solve, sqrt, together)

from .model import B, D, M3, beta, energy, f3, kF, lam, s, s0, tau, u, w
from .rewrite import exact_antiderivative, solve_linear

U, W = Symbol("U", real=True), Symbol("W", real=True)  # u and w as plain variables


def _derivative_of(function, order=1):
    return Derivative(function(s), (s, order))


def lancret_separation(lancret_1):
    """(eq_B1) with tau_F = u / B, solved for B'/B: u'(M3 - 3u) / (u (M3 - u)) (lancret_separation)."""
    substituted = lancret_1.subs(tau(s), u(s) / B(s)).doit()
    slope = solve_linear(expand(substituted), _derivative_of(B))
    return Eq(_derivative_of(B) / B(s), factor(slope / B(s)))


def lancret_B(separation):
    """B = lambda u (M3 - u)^2: log B integrated in u by partial fractions (lancret_B)."""
    rate = separation.rhs / _derivative_of(u)  # d(log B)/du
    if rate.has(Derivative):
        raise ValueError("(lancret_separation) is not separable in u")
    logarithm = integrate(apart(rate.subs(u(s), U), U), U)
    stiffness = expand(lam * exp(logarithm)).subs(U, u(s))
    if expand(together(stiffness.diff(s) / stiffness - separation.rhs)) != 0:
        raise ValueError("the integrated stiffness does not satisfy (lancret_separation)")
    return Eq(B(s), factor(stiffness))


def lancret_torsion(stiffness):
    """tau_F = u / B = 1 / (lambda (M3 - u)^2) (lancret_torsion)."""
    return Eq(tau(s), factor(u(s) / stiffness.rhs))


def lancret_B_of_w(stiffness):
    """B with w = M3 - u: lambda (M3 - w) w^2 (lancret_B_of_w)."""
    return Eq(B(s), factor(stiffness.rhs.subs(u(s), M3 - w(s))))


def lancret_torsion_of_w(torsion):
    """tau_F with w = M3 - u: 1 / (lambda w^2) (lancret_torsion_of_w)."""
    return Eq(tau(s), factor(torsion.rhs.subs(u(s), M3 - w(s))))


def lancret_w_ode(curvature_torsion, stiffness, torsion):
    """(eq_B2) on this branch: the numerator of its left side, a third-order equation for w (lancret_w_ode)."""
    substituted = curvature_torsion.subs(tau(s), torsion.rhs).subs(B(s), stiffness.rhs).doit()
    numerator = fraction(together(expand(substituted)))[0]
    highest = _derivative_of(w, 3)
    leading = expand(numerator).coeff(highest)
    # normalise: the coefficient of w''' becomes lambda^2 w^4, as (lancret_w_ode) is usually written
    scale = factor(leading / (lam**2 * w(s) ** 4))
    if scale.has(s):
        raise ValueError("(eq_B2) on this branch does not have a constant leading factor")
    return collect(expand(numerator / scale), [highest], evaluate=True)


def lancret_first_integral(ode):
    """Divided by lambda^2 w^2 (the factor that makes it exact), integrated once:
    w^2 w'' - (1 + beta^2) / (lambda^2 w) = -D/2 (lancret_first_integral)."""
    once = exact_antiderivative(expand(ode / (lam**2 * w(s) ** 2)), w)
    return Eq(once, -D / 2)


def lancret_energy(first_integral):
    """Times 2 w' / w^2 (exact again), integrated: w'^2 = 2E + D/w - (1 + beta^2)/(lambda^2 w^2) (lancret_energy)."""
    factor_ = 2 * _derivative_of(w) / w(s) ** 2
    twice = exact_antiderivative(expand((first_integral.lhs - first_integral.rhs) * factor_), w)
    slope_squared = solve(Eq(twice, 2 * energy), _derivative_of(w) ** 2)
    if len(slope_squared) != 1:
        raise ValueError("the second integral is not solved by one w'^2")
    return Eq(_derivative_of(w) ** 2, expand(slope_squared[0]))


def lancret_closed_form(energy_law):
    """D = 0: q = w^2 has q'' = 4E; with the energy relation, w^2 = (1 + beta^2)/(2 E lambda^2) + 2E (s - s0)^2
    (lancret_closed_form)."""
    q = Symbol("q")
    square = energy_law.rhs.subs(D, 0)
    # q' = 2 w w', so q'^2 = 4 w^2 (2E - (1 + beta^2)/(lambda^2 w^2)) = 4 w^2 square
    slope_squared = expand(4 * w(s) ** 2 * square).subs(w(s) ** 2, q)
    if slope_squared.has(w(s)):
        raise ValueError("the D = 0 energy relation is not a relation for w^2")
    curvature_of_q = expand(slope_squared.diff(q) / 2)  # d/ds (q'^2) = 2 q' q'' = (d slope_squared/dq) q'
    Q = Function("Q", real=True)
    general = dsolve(Eq(Derivative(Q(s), (s, 2)), curvature_of_q), Q(s)).rhs
    constants = sorted(general.free_symbols - {s, energy, beta, lam}, key=str)
    constraint = expand(general.diff(s) ** 2 - slope_squared.subs(q, general))
    coefficients = [constraint.coeff(s, k) for k in range(3)]
    (offset, slope) = constants
    fixed = solve([c for c in coefficients if c != 0], offset, dict=True)
    if len(fixed) != 1:
        raise ValueError("the constants of q'' = 4E are not fixed by the energy relation")
    shaped = expand(general.subs(fixed[0]).subs(slope, -curvature_of_q * s0))  # q' = 0 at s = s0
    return Eq(w(s) ** 2, _completed_square(shaped, s, s0))


def _completed_square(quadratic, variable, centre):
    """a x^2 + b x + c as a (x - centre)^2 + (c - b^2 / (4a)), checking that the vertex is at `centre`."""
    a, b, c = (quadratic.coeff(variable, k) for k in (2, 1, 0))
    if expand(-b / (2 * a) - centre) != 0:
        raise ValueError("the vertex of the quadratic is not at the given centre")
    return a * (variable - centre) ** 2 + factor(expand(c - b**2 / (4 * a)))


def lancret_admissible(closed_form):
    """D = 0: w^2 = M3^2 (so u = 0 and B = 0 on the branch 0 < w < M3) at s = s0 -+ h; h is returned
    (lancret_admissible)."""
    edges = solve(Eq(closed_form.rhs, M3**2), s)
    offsets = [expand(edge - s0) for edge in edges]
    if len(offsets) != 2 or expand(offsets[0] + offsets[1]) != 0:
        raise ValueError("w^2 = M3^2 does not have two roots symmetric about s0")
    half_width = next(offset for offset in offsets if not offset.could_extract_minus_sign())
    return Eq(Symbol("h", positive=True), half_width)


def lancret_turning_point(energy_law):
    """Where w' = 0: the roots of w^2 (w'^2) = 2E w^2 + D w - (1 + beta^2)/lambda^2 (lancret_turning_point)."""
    quadratic = expand(energy_law.rhs.subs(w(s), W) * W**2)
    return Matrix(solve(quadratic, W))


def lancret_quadrature(energy_law, turning):
    """General D: s - s0 = int_{w0}^{w} dW / sqrt(2E + D/W - (1 + beta^2)/(lambda^2 W^2)), w0 a turning point
    (lancret_quadrature)."""
    integrand = 1 / sqrt(energy_law.rhs.subs(w(s), W))
    return Eq(s - s0, Integral(integrand, (W, turning[0], w(s))))


def lancret_force(force, stiffness, torsion, lancret, tension):
    """(F2) on the branch: F = beta w' n + k_F w b + f3 t, with f3 from (f3_2) (lancret_force)."""
    values = {kF(s): lancret.rhs}
    frenet = force.subs(values).subs(f3(s), tension.rhs).subs(tau(s), torsion.rhs).subs(B(s), stiffness.rhs).doit()
    return frenet.applyfunc(lambda component: factor(expand(component)))


def lancret_force_magnitude(force, first_integral, energy_law):
    """|F|^2 with w'' from (lancret_first_integral) and w'^2 from (lancret_energy): the constant
    2 E beta^2 + lambda^2 D^2 / 4 (lancret_force_magnitude)."""
    curvature_of_w = solve_linear(first_integral.lhs - first_integral.rhs, _derivative_of(w, 2))
    squared = expand(sum(component**2 for component in force).subs(_derivative_of(w, 2), curvature_of_w))
    constant = factor(expand(squared.subs(_derivative_of(w) ** 2, energy_law.rhs)))
    if constant.has(s):
        raise ValueError("|F|^2 is not constant along the branch")
    return Eq(Symbol(r"\left|\mathbf{F}\right|^{2}"), constant)


def lancret_untwisted(stiffness):
    """M3 = 0: B = lambda u^3, so tau_F = u / B = (lambda B^2)^(-1/3) (lancret_untwisted)."""
    return Eq(B(s), factor(stiffness.rhs.subs(M3, 0)))
