"""The derivations beyond the paper, each judged by a route of its own (not the derivation's).

- the Jacobi systems (jac_system, jac_frenet) against a numeric linearisation of the nonlinear
  statics in the lab (F' = 0, M' = F x d3, d_i' = k x d_i, x' = d3): the perturbed state is
  mapped to the lab, the first order in eps is taken by a central difference at 50 digits;
- the Lancret family's closed forms: the half width (lancret_admissible) where B of the branch
  vanishes, the quadrature (lancret_quadrature) and |F| (lancret_force_magnitude) along w
  integrated from a turning point by (lancret_first_integral);
- the elastica identities (elastica_angle, elastica_force, elastica_first_integral,
  elastica_tension, elastica_energy) against the planar moment balance M' = F x t in the lab;
- the inverse design: the starting force (inverse_force_x, inverse_force_y) against the same
  balance at s = 0, the helix stiffness (inverse_helix_stiffness on inverse_helix_energy) against
  the paper's (eq_B1), (eq_B2).

Each judge takes `result` (label -> derived object) so that a test can hand it a planted fault.
"""
import random
from functools import lru_cache

import mpmath
from sympy import Derivative, Dummy, Matrix, Rational, Symbol, cos, lambdify, sin, sqrt
from sympy.core.function import AppliedUndef

from derive.elastica import START_RATES, Fx, Fy
from derive.inverse import q
from derive.jacobi import AXIAL, Fb, Fn
from derive.model import B, C, D, M3, beta, energy, f1, f2, f3, k1, k2, k3, kF, lam, s, s0, tau, theta, w
from derive.registry import result as derived
from derive.rewrite import solve_linear

from .solutions import FAILED, UNDECIDED, VERIFIED
from .zero import all_zero

DIGITS = 50
ZERO, NONZERO = 10 - DIGITS, -DIGITS // 3  # decimal exponents of |residual| / scale: below ZERO a zero, above NONZERO not
SEED = 0


def _row(name, statement, checks, method, residual=None, threshold=None):
    """One row from (description, True / False / None) steps, as in checks.theorems."""
    marks = [ok for _, ok in checks]
    status = VERIFIED if all(x is True for x in marks) else FAILED if any(x is False for x in marks) else UNDECIDED
    detail = statement + " Checked: " + "; ".join(f"{what} [{'ok' if ok is True else 'NO' if ok is False else '?'}]"
                                                     for what, ok in checks)
    return {"name": name, "status": status, "method": method, "max_residual": None if residual is None else float(residual),
            "detail": detail, "threshold": threshold, "residuals": len(checks)}


def _relative(pairs):
    """(True / False / None, largest |value| / scale) of (value, scale) pairs, decided like checks.zero."""
    ratios = [abs(value) / max(scale, mpmath.mpf(10) ** -DIGITS) for value, scale in pairs]
    worst = max(ratios)
    if worst <= mpmath.mpf(10) ** ZERO:
        return True, worst
    if worst > mpmath.mpf(10) ** NONZERO:
        return False, worst
    return None, worst


def _number(rng, low, high, denominator=97):
    """A seeded rational in [low, high]."""
    return Rational(rng.randint(int(low * denominator), int(high * denominator)), denominator)


def _mp(x):
    return mpmath.mpf(x.p) / x.q if isinstance(x, Rational) else mpmath.mpf(x)


def _evaluator(expr, keys):
    """expr with each of `keys` (applied functions, symbols) as an argument, evaluated by mpmath."""
    placeholders = [Dummy(f"a{i}") for i in range(len(keys))]
    plain = expr.xreplace(dict(zip(keys, placeholders)))
    if plain.atoms(AppliedUndef) or plain.atoms(Derivative):
        raise ValueError(f"{expr} holds more than {keys}")
    return lambdify(placeholders, plain, "mpmath")


# -- the Jacobi systems against the nonlinear statics ----------------------------------------

def _skew(v):
    return mpmath.matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _cross(a, b):
    return mpmath.matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _column(m, j):
    return mpmath.matrix([m[0, j], m[1, j], m[2, j]])


def _statics_rates(directors, force, moment, bending, twisting):
    """The nonlinear statics in the lab: d_i' = k x d_i, x' = d3, F' = 0, M' = F x d3, M = B k1 d1 + B k2 d2 + C k3 d3."""
    body = directors.T * moment  # components in the directors (d_i . M to first order for a perturbed frame)
    twist = [body[0] / bending, body[1] / bending, body[2] / twisting]
    tangent = _column(directors, 2)
    return directors * _skew(twist), tangent, mpmath.matrix(3, 1), _cross(force, tangent)


def _perturbation_residual(eps, base, unknowns, rates):
    """d/ds of the perturbed lab state (Y' = A Y) minus the statics evaluated on it, 18 numbers.

    base: (E, Omega, directors, force, moment, bending, twisting) with E the reference basis
    (columns, E' = E [Omega]) in which Y = (w, delta x, delta F, delta M) is written.
    """
    basis, turning, directors, force, moment, bending, twisting = base
    part = lambda v, i: mpmath.matrix(v[3 * i: 3 * i + 3])
    (rotation, shift, dforce, dmoment), (rotation_rate, shift_rate, dforce_rate, dmoment_rate) = (
        [part(v, i) for i in range(4)] for v in (unknowns, rates))
    basis_rate = basis * _skew(turning)
    directors_rate, tangent, _, moment_rate = _statics_rates(directors, force, moment, bending, twisting)
    lab_rotation = basis * rotation
    lab_rotation_rate = basis_rate * rotation + basis * rotation_rate
    perturbed = (mpmath.eye(3) + eps * _skew(lab_rotation)) * directors
    along = lambda v, v_rate: eps * (basis_rate * v + basis * v_rate)  # d/ds of eps E v
    claimed = (eps * _skew(lab_rotation_rate) * directors + (mpmath.eye(3) + eps * _skew(lab_rotation)) * directors_rate,
               tangent + along(shift, shift_rate), along(dforce, dforce_rate), moment_rate + along(dmoment, dmoment_rate))
    law = _statics_rates(perturbed, force + eps * basis * dforce, moment + eps * basis * dmoment, bending, twisting)
    residual = [claimed[0][i, j] - law[0][i, j] for i in range(3) for j in range(3)]
    for claim, value in zip(claimed[1:], law[1:]):
        residual += [claim[i] - value[i] for i in range(3)]
    sizes = [abs(claimed[0][i, j]) + abs(law[0][i, j]) for i in range(3) for j in range(3)]
    for claim, value in zip(claimed[1:], law[1:]):
        sizes += [abs(claim[i]) + abs(value[i]) for i in range(3)]
    return residual, sizes


def _first_order(base, unknowns, rates):
    """(first-order residual, first-order size) of the perturbation, by a central difference in eps."""
    with mpmath.workdps(2 * DIGITS):  # eps^2 and the rounding over eps both below 10^-DIGITS
        eps = mpmath.mpf(10) ** -(DIGITS * 3 // 4)
        plus, size_plus = _perturbation_residual(eps, base, unknowns, rates)
        minus, size_minus = _perturbation_residual(-eps, base, unknowns, rates)
        value = max(abs(p - m) / (2 * eps) for p, m in zip(plus, minus))
        scale = max(abs(p - m) / (2 * eps) for p, m in zip(size_plus, size_minus)) + max(abs(y) for y in unknowns)
    return +value, +scale


def _turn(angle):
    """Columns d1, d2, d3 in (n, b, t): the Frenet frame turned by xi about t (def_xi)."""
    c, s_ = mpmath.cos(angle), mpmath.sin(angle)
    return mpmath.matrix([[c, -s_, 0], [s_, c, 0], [0, 0, 1]])


def _director_state(rng):
    """A random state in the director basis: (values for jac_system, base of the perturbation)."""
    strains = [_number(rng, -2, 2) for _ in range(3)]
    forces = [_number(rng, -2, 2) for _ in range(3)]
    bending, twisting = _number(rng, 0.3, 3), _number(rng, 0.3, 3)
    values = dict(zip((k1(s), k2(s), k3(s), f1(s), f2(s), f3(s), B(s), C(s)), strains + forces + [bending, twisting]))
    twist = [_mp(x) for x in strains]
    moment = mpmath.matrix([_mp(bending) * twist[0], _mp(bending) * twist[1], _mp(twisting) * twist[2]])
    directors = mpmath.eye(3)
    base = (directors, twist, directors, mpmath.matrix([_mp(x) for x in forces]), moment, _mp(bending), _mp(twisting))
    return values, base


def _frenet_state(rng, straight=False):
    """A random state in the Frenet basis (n, b, t), the directors turned by a random xi about t (k_F = 0 if straight)."""
    curvature, torsion, moment3 = _number(rng, 0.1, 2), _number(rng, -2, 2), _number(rng, -2, 2)
    curvature = 0 * curvature if straight else curvature
    normal, binormal, axial = (_number(rng, -2, 2) for _ in range(3))
    bending, twisting = _number(rng, 0.3, 3), _number(rng, 0.3, 3)
    values = {kF(s): curvature, tau(s): torsion, M3: moment3, Fn(s): normal, Fb(s): binormal, f3(s): axial,
              B(s): bending, C(s): twisting}
    frenet = mpmath.eye(3)
    directors = frenet * _turn(_mp(_number(rng, 0, 6)))
    moment = mpmath.matrix([0, _mp(bending) * _mp(curvature), _mp(moment3)])  # M = B k_F b + M3 t
    base = (frenet, [0, _mp(curvature), _mp(torsion)], directors, mpmath.matrix([_mp(x) for x in (normal, binormal, axial)]),
            moment, _mp(bending), _mp(twisting))
    return values, base


def _straight_state(rng):
    return _frenet_state(rng, straight=True)


def _embedded(matrix, dropped):
    """A reduced system back in the twelve unknowns: the dropped ones constant (zero rows) and feeding nothing."""
    kept = [i for i in range(12) if i not in dropped]
    full = mpmath.matrix(12, 12)
    for row, i in enumerate(kept):
        for column, j in enumerate(kept):
            full[i, j] = matrix[row, column]
    return full


def _jacobi_pairs(system, state, samples=3):
    rng = random.Random(SEED)
    pairs, evaluate = [], None
    with mpmath.workdps(DIGITS):
        for _ in range(samples):
            values, base = state(rng)
            keys = sorted(values, key=str)
            evaluate = evaluate or _evaluator(system, keys)
            matrix = mpmath.matrix(evaluate(*(values[key] for key in keys)).tolist())
            matrix = _embedded(matrix, AXIAL) if matrix.rows == 12 - len(AXIAL) else matrix
            unknowns = mpmath.matrix([_mp(_number(rng, -1, 1)) for _ in range(12)])
            pairs.append(_first_order(base, unknowns, matrix * unknowns))
    return pairs


def check_jacobi(result=derived):
    """jac_system (director basis), jac_frenet (Frenet basis) and jac_straight (k_F = 0, the two axial unknowns
    constant and feeding nothing) against the linearised nonlinear statics."""
    checks, worst = [], 0
    for label, state, basis in (("jac_system", _director_state, "the directors"), ("jac_frenet", _frenet_state, "(n, b, t)"),
                                ("jac_straight", _straight_state, "(n, b, t) with k_F = 0")):
        zero, residual = _relative(_jacobi_pairs(result(label), state))
        checks.append((f"({label}) Y' = A Y is the first order of the lab statics, Y in {basis}, 3 random states", zero))
        worst = max(worst, residual)
    return _row("Jacobi system = linearised statics", "A perturbed state (directors turned by eps w, x, F, M moved by "
                "eps dx, dF, dM) with Y' = A Y solves the nonlinear statics to first order in eps.", checks,
                f"numeric ({DIGITS} digits, central difference in eps)", worst, f"1e{ZERO}")


# -- the Lancret family's closed forms ------------------------------------------------------

def _lancret_parameters(rng):
    """lambda, E, beta, s0 at random and M3 large enough that the inner branch exists."""
    values = {lam: _number(rng, 1, 5), energy: _number(rng, 0.05, 1), beta: _number(rng, 0.2, 3), s0: _number(rng, -2, 2)}
    lowest = (1 + values[beta] ** 2) / (2 * values[energy] * values[lam] ** 2)  # M3^2 must exceed the vertex of w^2
    values[M3] = Rational(int(mpmath.sqrt(_mp(lowest)) * 97) + 1 + rng.randint(1, 97), 97)
    return values


def check_lancret_half_width(result=derived, samples=3):
    """(lancret_admissible): w^2 = M3^2 at s0 +- h, B of the branch positive inside, negative outside."""
    rng = random.Random(SEED)
    half, square = result("lancret_admissible").rhs, result("lancret_closed_form").rhs
    stiffness = result("lancret_B_of_w").rhs
    edges, inside, outside = [], True, True
    with mpmath.workdps(DIGITS):
        for _ in range(samples):
            values = _lancret_parameters(rng)
            h = half.subs(values)
            if not (h.is_real and h > 0):
                inside = False
                continue
            w_squared = lambda at: _mp(square.subs(values).subs(s, at).evalf(DIGITS + 10))
            bending = lambda at: _mp(stiffness.subs(values).subs(w(s), sqrt(square.subs(values).subs(s, at))).evalf(DIGITS + 10))
            moment = _mp(values[M3])
            for side in (-1, 1):
                edges.append((w_squared(values[s0] + side * h) - moment**2, moment**2))
                inside = inside and all(bending(values[s0] + side * h * t) > 0 for t in (0, Rational(1, 2), Rational(9, 10)))
                outside = outside and bending(values[s0] + side * h * Rational(11, 10)) < 0
    zero, residual = _relative(edges) if edges else (False, mpmath.mpf(1))
    checks = [("w^2 of (lancret_closed_form) is M3^2 at s0 -+ h (B = 0 there)", zero),
              ("B = lambda (M3 - w) w^2 > 0 at s0, s0 -+ h/2, s0 -+ 9h/10", inside),
              ("B < 0 at s0 -+ 11h/10", outside)]
    return _row("Lancret half width (lancret_admissible)", "h is the half width of the interval where B of the "
                "D = 0 branch is positive.", checks, f"numeric ({DIGITS} digits, {samples} random parameter sets)",
                residual, f"1e{ZERO}")


def _lancret_trajectory(rng):
    """Random parameters with D != 0 and w'' as a function of w from (lancret_first_integral), which T6 judges."""
    values = {lam: _number(rng, 1, 5), energy: _number(rng, 0.05, 1), beta: _number(rng, 0.2, 3), D: _number(rng, -0.5, 0.5)}
    law = derived("lancret_first_integral")
    second = _evaluator(solve_linear(law.lhs - law.rhs, Derivative(w(s), (s, 2))).subs(values), [w(s)])
    return values, second


@lru_cache(maxsize=4)
def _lancret_samples(samples, digits=30, points=(Rational(1, 2), Rational(3, 2))):
    """(values, start, [(t, w(t), w'(t), w''(t))]) for `samples` random parameter sets.

    The start is the judge's own root w0 < 0 of w^2 w'^2 = 2E w^2 + D w - (1 + beta^2)/lambda^2 at w' = 0.
    """
    rng = random.Random(SEED)
    found = []
    with mpmath.workdps(digits):
        for _ in range(samples):
            values, second = _lancret_trajectory(rng)
            E_, D_, a_ = _mp(values[energy]), _mp(values[D]), _mp((1 + values[beta] ** 2) / values[lam] ** 2)
            start = (-D_ - mpmath.sqrt(D_**2 + 8 * E_ * a_)) / (4 * E_)
            path = mpmath.odefun(lambda t, y: [y[1], second(y[0])], 0, [start, mpmath.mpf(0)])
            found.append((values, start, [(t, *path(_mp(t)), second(path(_mp(t))[0])) for t in points]))
    return found


def check_lancret_quadrature(result=derived, samples=2, digits=30):
    """(lancret_quadrature) against w integrated by (lancret_first_integral) from its turning point."""
    quadrature = result("lancret_quadrature")
    integral = quadrature.rhs
    (variable, lower, _), integrand = integral.limits[0], integral.function
    pairs, turning = [], True
    for values, start, trajectory in _lancret_samples(samples, digits):
        with mpmath.workdps(2 * digits):  # the root w0 to twice the digits: an error d in it costs sqrt(d)
            lower_value = _mp(lower.subs(values).evalf(2 * digits + 10))
            turning = turning and abs(lower_value - start) <= mpmath.mpf(10) ** (5 - digits) * abs(start)
            evaluate = _evaluator(integrand.subs(values), [variable])
            for t, value, slope, _ in trajectory:
                # w is even about the turning point: at s = s0 - t, w' > 0 and the quadrature's root is positive
                claimed = mpmath.quad(lambda x: mpmath.re(evaluate(x)), [lower_value, value])
                pairs.append((claimed - (-_mp(t)), _mp(t)))
    zero, residual = _relative_at(pairs, digits)
    checks = [("the lower limit is the turning point w0 the integration starts from", turning),
              ("s - s0 equals the integral from w0 to w(s), w integrated from w0 with w' = 0 at s0 (s < s0)", zero)]
    return _row("Lancret quadrature (lancret_quadrature)", "The quadrature gives s on the family for D != 0.", checks,
                f"numeric ({digits} digits, ODE integrated, {samples} random parameter sets)", residual, f"1e{5 - digits}")


def check_lancret_force(result=derived, samples=2, digits=30):
    """(lancret_force_magnitude) against |F|^2 of (lancret_force) along integrated w, D != 0."""
    force, size = result("lancret_force"), result("lancret_force_magnitude").rhs
    keys = [w(s), Derivative(w(s), s), Derivative(w(s), (s, 2))]
    pairs = []
    for values, _, trajectory in _lancret_samples(samples, digits):
        squared = _evaluator(sum(c**2 for c in force).subs(values).doit(), keys[::-1])
        with mpmath.workdps(digits):
            claimed = _mp(size.subs(values).evalf(digits + 10))
            for _, value, slope, curvature in trajectory:
                along = squared(curvature, slope, value)
                pairs.append((along - claimed, abs(along) + abs(claimed)))
    zero, residual = _relative_at(pairs, digits)
    checks = [("|F|^2 of (lancret_force) is the constant of (lancret_force_magnitude) at two points of each trajectory",
               zero)]
    return _row("Lancret force magnitude (lancret_force_magnitude)", "|F| is constant on the family, D != 0 included.",
                checks, f"numeric ({digits} digits, ODE integrated, {samples} random parameter sets)", residual,
                f"1e{5 - digits}")


def _relative_at(pairs, digits):
    """As _relative, for values computed at `digits` (zero below 1e(5 - digits), nonzero above 1e(-digits/3))."""
    ratios = [abs(value) / max(scale, mpmath.mpf(10) ** -digits) for value, scale in pairs]
    worst = max(ratios) if ratios else mpmath.mpf(1)
    if ratios and worst <= mpmath.mpf(10) ** (5 - digits):
        return True, worst
    return (False if not ratios or worst > mpmath.mpf(10) ** (-digits // 3) else None), worst


# -- the elastica against the planar moment balance in the lab ------------------------------

def _planar_balance():
    """F = (F_x, F_y) fixed, t = (cos theta, sin theta), M = B theta' z with M' = F x t: v', v'' of v = B k_F."""
    force = Matrix([Fx, Fy, 0])
    tangent, normal = Matrix([cos(theta(s)), sin(theta(s)), 0]), Matrix([-sin(theta(s)), cos(theta(s)), 0])
    rate = force.cross(tangent)[2]
    second = rate.diff(s).subs(Derivative(theta(s), s), kF(s))
    return force, tangent, normal, rate, second


def _on_balance(expr, rate, second):
    moment = B(s) * kF(s)
    return expr.subs(Derivative(moment, (s, 2)), second).subs(Derivative(moment, s), rate)


def check_elastica(result=derived):
    """(elastica_angle), (elastica_force), (elastica_first_integral), (elastica_tension), (elastica_energy) from M' = F x t."""
    force, tangent, normal, rate, second = _planar_balance()
    angle, frenet = result("elastica_angle"), result("elastica_force")
    energy_law = result("elastica_energy").rhs
    (uniform,) = [x for x in energy_law.free_symbols if x.name == "B_0"] or [Symbol("B_0", positive=True)]
    along = lambda e: all_zero([e]).zero
    energy_rate = energy_law.diff(s).subs(Derivative(theta(s), (s, 2)), rate / uniform)
    checks = [
        ("(elastica_angle): (B theta')' = (F x t) . z", along(angle.rhs - rate)),
        ("(elastica_force): F . n = -v', F . t = v''/k_F", all_zero([_on_balance(frenet[0], rate, second) - force.dot(normal),
                                                              frenet[1], _on_balance(frenet[2], rate, second) - force.dot(tangent)]).zero),
        ("(elastica_first_integral): v'^2 + (v''/k_F)^2 = F_x^2 + F_y^2",
         along(_on_balance(result("elastica_first_integral").rhs, rate, second) - force.dot(force))),
        ("(elastica_tension): f3 = F . t", along(result("elastica_tension").rhs - force.dot(tangent))),
        ("(elastica_energy): H' = 0 on B theta'' = (F x t) . z, B uniform", along(energy_rate)),
    ]
    return _row("elastica identities", "The elastica's laws follow from F constant and M' = F x t in the lab, M = B theta' z.",
                checks, "symbolic; numeric (50 digits) where needed")


# -- the inverse design ---------------------------------------------------------------------

def check_inverse_force(result=derived):
    """(inverse_force_x), (inverse_force_y): at the start (theta = 0) v' = (F x t) . z, v'' = k_F (F x n) . z."""
    force, tangent, normal, rate, second = _planar_balance()
    start_curvature = Symbol("kappa_start", positive=True)
    at_start = {theta(s): 0, kF(s): start_curvature}
    rates = {START_RATES[0]: rate.subs(at_start), START_RATES[1]: second.subs(at_start)}
    recovered = [result(label).rhs.subs(kF(0), start_curvature).subs(rates) for label in ("inverse_force_x", "inverse_force_y")]
    checks = [("(inverse_force_x) returns F_x from v'(0), v''(0) of M' = F x t", all_zero([recovered[0] - Fx]).zero),
              ("(inverse_force_y) returns F_y", all_zero([recovered[1] - Fy]).zero)]
    return _row("inverse design: starting force", "The force read from B k_F at the start is the force of the "
                "moment balance.", checks, "symbolic")


def _q_rates(energy_relation):
    """q'' and q''' as functions of (q, q') on the energy relation q^2 q'^2 = R(q) (differentiated)."""
    Q0, Q1 = Symbol("Q0"), Symbol("Q1", positive=True)
    right = energy_relation.rhs.subs(q(s), Q0)
    second = (right.diff(Q0) - 2 * Q0 * Q1**2) / (2 * Q0**2)
    third = second.diff(Q0) * Q1 + second.diff(Q1) * second
    return Q0, Q1, right, second, third


def check_inverse_helix(result=derived, samples=4):
    """(inverse_helix_stiffness) with tau_F = q^-2 in the paper's (eq_B1) for any q, and in (eq_B2) on (inverse_helix_energy)."""
    stiffness, relation = result("inverse_helix_stiffness").rhs, result("inverse_helix_energy")
    on_family = lambda e: e.subs(B(s), stiffness).subs(tau(s), q(s) ** -2).doit()
    first = all_zero([on_family(derived("eq_B1"))]).zero
    Q0, Q1, right, second, third = _q_rates(relation)
    residual = on_family(derived("eq_B2"))
    keys = [Derivative(q(s), (s, 3)), Derivative(q(s), (s, 2)), Derivative(q(s), s), q(s)]
    rng = random.Random(SEED)
    pairs = []
    with mpmath.workdps(DIGITS):
        for _ in range(samples):
            values = {lam: _number(rng, 1, 5), energy: _number(rng, 0.1, 1), beta: _number(rng, 0.2, 3),
                      D: _number(rng, -0.5, 0.5), M3: _number(rng, 1, 4)}
            value = _number(rng, 2, 4)  # large enough that the energy relation has q'^2 > 0
            square = right.subs(values).subs(Q0, value) / value**2
            if not square > 0:
                continue
            point = {Q0: value, Q1: sqrt(square)}
            derivatives = [third.subs(values).subs(point), second.subs(values).subs(point), point[Q1], value]
            terms = residual.subs(values).expand().as_ordered_terms()
            parts = [_evaluator(term, keys)(*(_mp(x.evalf(DIGITS + 10)) for x in derivatives)) for term in terms]
            pairs.append((mpmath.fsum(parts), mpmath.fsum(abs(p) for p in parts)))
    zero, worst = _relative(pairs) if pairs else (False, mpmath.mpf(1))
    free = result("inverse_helix_free").rhs
    checks = [("(eq_B1) holds on tau_F = q^-2, B = (M3 - q/sqrt(lambda)) q^2 for every q", first),
              (f"(eq_B2) holds where q obeys (inverse_helix_energy), {samples} random points", zero),
              ("(tf_1) holds on B = M3 / tau_F of (inverse_helix_free)",
               all_zero([derived("tf_1").lhs - derived("tf_1").rhs.subs(B(s), free)]).zero)]
    return _row("inverse design: helix stiffness", "The designed stiffness makes the target torsion a Lancret "
                "equilibrium of the paper's (eq_B1), (eq_B2).", checks,
                f"symbolic; numeric ({DIGITS} digits) for (eq_B2)", worst, f"1e{ZERO}")


JUDGES = (check_jacobi, check_lancret_half_width, check_lancret_quadrature, check_lancret_force, check_elastica,
          check_inverse_force, check_inverse_helix)


def check_beyond():
    return [judge() for judge in JUDGES]
