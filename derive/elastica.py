"""The inhomogeneous elastica (planar, M3 = 0) forward and backwards (not in the paper).

With v = B k_F, (NLeq) divided by k_F^2 is (v''/k_F)' + k_F v' = 0. The force of a planar curve
is F = -v' n + (v''/k_F) t, whose size is constant on that equation; with the tangent angle theta
(theta' = k_F) and F fixed in the plane this is (B theta')' = F_x sin(theta) - F_y cos(theta).
Read backwards, y = v' solves a linear equation whose solutions are y = F_x sin(theta) -
F_y cos(theta): for a given curve, B k_F is an affine function of the position, a
three-parameter family of stiffness profiles that make the curve an equilibrium.
"""
from sympy import Derivative, Eq, Function, Symbol, cos, expand, sin, solve, symbols

from .appendix import BENDING_MOMENT
from .model import B, kF, s, tau, theta
from .rewrite import abbreviate, exact_antiderivative

Fx, Fy = symbols("F_x F_y", real=True)  # the force, constant in the plane of the curve
v0 = Symbol("v_0", real=True)  # B k_F at s = 0
X, Y = Function("X", real=True), Function("Y", real=True)  # the curve's position from its start
force_size = Symbol("|F|^2", nonnegative=True)

MOMENT = BENDING_MOMENT  # v = B k_F
TANGENT_ANGLE = {Derivative(theta(s), s): kF(s)}


def _v(order):
    return Derivative(MOMENT, (s, order)) if order else MOMENT


def elastica_nleq(nleq):
    """(NLeq) / k_F^2 = (v''/k_F)' + k_F v' with v = B k_F (elastica_nleq)."""
    form = Derivative(_v(2) / kF(s), s) + kF(s) * _v(1)
    value, restore = abbreviate(nleq / kF(s) ** 2 - form, [MOMENT])
    if expand(value.doit()) != 0:
        raise ValueError("(NLeq) / k_F^2 is not (v''/k_F)' + k_F v'")
    return form


def elastica_force(frenet_force, tension):
    """(F2) on a planar curve (tau_F = 0) with M3 = 0 and f3 from (f3): F = -v' n + (v''/k_F) t (elastica_force)."""
    M3 = [x for x in frenet_force.free_symbols if x.name == "M_3"]
    planar = frenet_force.subs(tau(s), 0).subs({m: 0 for m in M3}).subs(tension.lhs, tension.rhs)
    return planar.applyfunc(expand)


def elastica_first_integral(force, equation):
    """|F|^2 = v'^2 + (v''/k_F)^2, whose derivative is 2 (v''/k_F) times (elastica_nleq) (elastica_first_integral)."""
    size = force.dot(force)
    value, restore = abbreviate(size - 2 * force[2] * Symbol("marker") * equation, [MOMENT])
    rate = value.subs(Symbol("marker"), 0).diff(s) + value.diff(Symbol("marker"))  # d|F|^2/ds - 2 (v''/k_F) (elastica_nleq)
    if expand(rate.doit()) != 0:
        raise ValueError("|F|^2 is not constant on (elastica_nleq)")
    return Eq(force_size, restore(expand(value.subs(Symbol("marker"), 0))))


def elastica_angle(force):
    """F = (F_x, F_y) fixed, t = (cos theta, sin theta), n = (-sin theta, cos theta): F . n = -v' gives
    (B theta')' = F_x sin(theta) - F_y cos(theta); F . t = v''/k_F then follows (elastica_angle)."""
    normal, tangent = (-sin(theta(s)), cos(theta(s))), (cos(theta(s)), sin(theta(s)))
    along_normal = Fx * normal[0] + Fy * normal[1]
    along_tangent = Fx * tangent[0] + Fy * tangent[1]
    rate = solve(Eq(-_v(1), along_normal), _v(1))[0]  # v' from the normal component of (elastica_force)
    if force[0] != -_v(1):
        raise ValueError("(elastica_force) is expected with F . n = -v'")
    second = rate.diff(s).subs(TANGENT_ANGLE)
    if expand(second / kF(s) - along_tangent) != 0:
        raise ValueError("F . t = v''/k_F does not follow from F . n = -v'")
    return Eq(Derivative(B(s) * Derivative(theta(s), s), s), rate)


def elastica_energy(angle_equation):
    """Uniform B: H = B theta'^2 / 2 + F_x cos(theta) + F_y sin(theta) is constant, the first integral of
    theta' times (elastica_angle) (elastica_energy); Euler's elastica, a pendulum in the arclength."""
    bending = Symbol("B_0", positive=True)
    uniform = (angle_equation.lhs - angle_equation.rhs).subs(B(s), bending).doit()
    return Eq(Symbol("H"), expand(exact_antiderivative(expand(uniform * Derivative(theta(s), s)), theta)))


def elastica_tension(force, angle_equation):
    """F . t = v''/k_F with v'' from (elastica_angle): f3 = F_x cos(theta) + F_y sin(theta) (elastica_tension)."""
    second = angle_equation.rhs.diff(s).subs(TANGENT_ANGLE)
    tension = force[2].subs(_v(2), second)
    return Eq(Symbol("f_3"), expand(tension))


def inverse_y_equation(equation):
    """y = v' in (elastica_nleq): (y'/k_F)' + k_F y = 0, linear in y for a given k_F (inverse_y_equation)."""
    y = Function("y", real=True)
    return equation.subs(_v(2), Derivative(y(s), s)).subs(_v(1), y(s))


def inverse_y_solution(y_equation):
    """y = F_x sin(theta) - F_y cos(theta) with theta' = k_F: two solutions whose Wronskian is k_F, so
    every solution where k_F != 0 (inverse_y_solution)."""
    (y,) = [f.func for f in y_equation.atoms(Function) if f.func.__name__ == "y"]
    first, second = sin(theta(s)), -cos(theta(s))
    for solution in (first, second):
        if expand(y_equation.subs(y(s), solution).doit().subs(TANGENT_ANGLE).doit().subs(TANGENT_ANGLE)) != 0:
            raise ValueError(f"{solution} does not solve (inverse_y_equation)")
    wronskian = expand((first * second.diff(s) - first.diff(s) * second).subs(TANGENT_ANGLE))
    if expand(wronskian.subs(cos(theta(s)) ** 2, 1 - sin(theta(s)) ** 2)) != kF(s):
        raise ValueError("the two solutions are not independent")
    return Eq(y(s), Fx * first + Fy * second)


def inverse_stiffness(y_solution):
    """B = (v0 + F_x Y - F_y X) / k_F, X' = cos(theta), Y' = sin(theta): the moment B k_F is affine in
    the position of the target curve (inverse_stiffness)."""
    numerator = v0 + Fx * Y(s) - Fy * X(s)
    rate = numerator.diff(s).subs({Derivative(X(s), s): cos(theta(s)), Derivative(Y(s), s): sin(theta(s))})
    if expand(rate - y_solution.rhs) != 0:
        raise ValueError("v' of the family is not (inverse_y_solution)")
    return Eq(B(s), numerator / kF(s))


def _start_force(stiffness):
    """(F_x, F_y) from v'(0), v''(0) on (inverse_stiffness), the start at the origin with theta(0) = 0."""
    v = expand(stiffness.rhs * kF(s))
    at_start = {X(s): 0, Y(s): 0, theta(s): 0, kF(s): kF(0)}
    geometry = {Derivative(X(s), s): cos(theta(s)), Derivative(Y(s), s): sin(theta(s))}
    first = v.diff(s).subs(geometry).subs(TANGENT_ANGLE)
    second = first.diff(s).subs(geometry).subs(TANGENT_ANGLE)
    found = solve([Eq(START_RATES[0], first.subs(at_start)), Eq(START_RATES[1], second.subs(at_start))], [Fx, Fy], dict=True)
    if len(found) != 1:
        raise ValueError("v'(0), v''(0) do not fix the force")
    return found[0]


START_RATES = symbols("v_d1 v_d2", real=True)  # v'(0) and v''(0), from B and k_F and their derivatives at 0


def inverse_force_x(stiffness):
    """F_x = v''(0) / k_F(0): the force along the start's tangent (inverse_force_x)."""
    return Eq(Fx, _start_force(stiffness)[Fx])


def inverse_force_y(stiffness):
    """F_y = -v'(0): the force along the start's normal (inverse_force_y)."""
    return Eq(Fy, _start_force(stiffness)[Fy])
