"""The second variation: the statics linearised about an equilibrium (the Jacobi equations; not in the paper).

Every vector is written in the unperturbed director basis. The perturbation turns the directors by
a small rotation w (delta d_i = w x d_i, to first order in eps) and moves the force, the moment and
the centerline by delta F, delta M, delta x; each balance law of Sec. II is perturbed and its
first-order part in eps kept. The twelve unknowns Y = (w, delta x, delta F, delta M) then obey
Y' = A(s) Y, with the kinematic half (w, delta x) first: a clamped end fixes that half.
"""
from sympy import Derivative, Eq, Function, Matrix, Symbol, cos, diag, eye, expand, hessian, sin, solve, zeros

from .model import B, C, M3, TANGENT, cross, f1, f2, f3, k1, k2, k3, kF, moving_derivative, s, tau, vector, xi
from .rewrite import pythagoras

eps = Symbol("epsilon", real=True)  # size of the perturbation
Fn, Fb = Function("F_n", real=True), Function("F_b", real=True)  # F . n and F . b of (F2)


def _unknown(stem):
    return vector(*(Function(f"{stem}_{i}", real=True)(s) for i in (1, 2, 3)))


ROTATION = _unknown("w")  # w = w1 d1 + w2 d2 + w3 d3
DISPLACEMENT = _unknown(r"\delta x")
FORCE_VARIATION = _unknown(r"\delta F")
MOMENT_VARIATION = _unknown(r"\delta M")
JACOBI_UNKNOWNS = tuple(ROTATION) + tuple(DISPLACEMENT) + tuple(FORCE_VARIATION) + tuple(MOMENT_VARIATION)


def first_order(expr):
    """The part of expr linear in eps."""
    return expr.applyfunc(lambda e: expand(e.diff(eps).subs(eps, 0).doit()))


def jac_directors():
    """Perturbed directors d_i + eps w x d_i (columns), in the unperturbed director basis (jac_directors)."""
    unit = eye(3)
    return Matrix.hstack(*[unit[:, i] + eps * cross(ROTATION, unit[:, i]) for i in range(3)])


def jac_twist(directors, twist):
    """delta k from (dis) perturbed: (d_i + eps w x d_i)' = (k + eps delta k) x (d_i + eps w x d_i) (jac_twist)."""
    unknown = vector(*(Symbol(f"delta_k{i}") for i in (1, 2, 3)))
    equations = []
    for i in range(3):
        balance = moving_derivative(directors[:, i], twist) - cross(twist + eps * unknown, directors[:, i])
        equations += list(first_order(balance))
    solution = solve(equations, list(unknown), dict=True)
    if len(solution) != 1:
        raise ValueError(f"(dis) perturbed does not fix delta k: {solution}")
    return unknown.subs(solution[0])


def jac_strain(twist_variation, directors, twist):
    """Variation of the strains k_i = k . d_i: delta k_i = w_i' + (k x w)_i (jac_strain)."""
    perturbed = twist + eps * twist_variation
    return first_order(vector(*(perturbed.dot(directors[:, i]) for i in range(3))))


def jac_moment(constitutive, strain_variation, directors):
    """(kir1_c) perturbed: delta M, the first-order part of sum_i M_i(k + eps delta k) d_i (jac_moment)."""
    strains = {k1(s): k1(s) + eps * strain_variation[0], k2(s): k2(s) + eps * strain_variation[1],
               k3(s): k3(s) + eps * strain_variation[2]}
    return first_order(directors * constitutive.subs(strains))


def jac_legendre(moment_variation):
    """Hessian of the strain energy (B k1^2 + B k2^2 + C k3^2)/2 in the strains, equal to d(delta M)/d(w') (jac_legendre).

    The conjugate-point test decides stability when this is positive definite: B > 0 and C > 0.
    """
    strains = [Symbol(f"kappa_{i}") for i in (1, 2, 3)]
    energy = (B(s) * strains[0] ** 2 + B(s) * strains[1] ** 2 + C(s) * strains[2] ** 2) / 2
    stiffness = hessian(energy, strains)
    rates = [Derivative(w, s) for w in ROTATION]
    response = Matrix(3, 3, lambda i, j: moment_variation[i].diff(rates[j]))
    if expand(response - stiffness) != zeros(3, 3):
        raise ValueError("delta M does not respond to w' through the Hessian of the strain energy")
    return stiffness


def jac_force(twist, force):
    """(kir1_a) perturbed: delta F' + k x delta F = 0 (jac_force)."""
    return first_order(moving_derivative(force + eps * FORCE_VARIATION, twist))


def jac_moment_balance(moment, force, twist, directors):
    """(kir1_b) perturbed, with the perturbed d3: delta M' + k x delta M - delta F x d3 - F x (w x d3) = 0 (jac_moment_balance)."""
    perturbed = moving_derivative(moment + eps * MOMENT_VARIATION, twist) - cross(force + eps * FORCE_VARIATION, directors[:, 2])
    return first_order(perturbed)


def jac_position(twist, directors):
    """x' = d3 perturbed: delta x' + k x delta x = w x d3 (jac_position)."""
    return first_order(moving_derivative(eps * DISPLACEMENT, twist) - (directors[:, 2] - TANGENT))


def jac_system(moment_variation, force_balance, moment_balance, position):
    """Y' = A Y: the four perturbed laws solved for (w', delta x', delta F', delta M') (jac_system)."""
    equations = list(MOMENT_VARIATION - moment_variation) + list(position) + list(force_balance) + list(moment_balance)
    rates = [Derivative(y, s) for y in JACOBI_UNKNOWNS]
    solution = solve(equations, rates, dict=True)
    if len(solution) != 1:
        raise ValueError("the perturbed laws do not fix Y'")
    values = Matrix([solution[0][rate] for rate in rates])
    placeholders = [Symbol(f"y_{i}") for i in range(len(JACOBI_UNKNOWNS))]
    values = values.subs(dict(zip(JACOBI_UNKNOWNS, placeholders)))
    matrix = values.jacobian(placeholders).applyfunc(expand)
    if expand(values - matrix * Matrix(placeholders)) != zeros(len(placeholders), 1):
        raise ValueError("Y' is not linear in Y")
    return matrix


def _blocks(rotation):
    return diag(*([rotation] * 4))


def jac_frenet(system, directors, k1_law, k2_law, twist_law, frenet_force, twist_rate):
    """A in the frame (n, b, t) turned by -xi about d3: R A R^T + R' R^T with R from (def_xi) (jac_frenet).

    Because bending is isotropic (B for both k1 and k2), xi drops out: the result needs k_F, tau_F
    and the Frenet force components, never the twist angle.
    """
    rotation = _blocks(directors)
    (force,) = solve([frenet_force[0] - Fn(s), frenet_force[1] - Fb(s)], [f1(s), f2(s)], dict=True)
    force = {name: pythagoras(value, xi(s)) for name, value in force.items()}
    state = {k1_law.lhs: k1_law.rhs, k2_law.lhs: k2_law.rhs, k3(s): twist_law.rhs, **force}
    turning = rotation.diff(s).subs(twist_rate.lhs, twist_rate.rhs) * rotation.T
    frenet = rotation * system.subs(state) * rotation.T + turning
    frenet = frenet.subs(Derivative(xi(s), s), twist_rate.rhs).applyfunc(lambda e: pythagoras(e, xi(s)))
    if frenet.has(xi(s)):
        raise ValueError("the twist angle survives in the Frenet-frame Jacobi matrix")
    return frenet


AXIAL = (5, 8)  # delta x . t and delta F . t in Y


def jac_straight(frenet_system):
    """k_F = 0: delta x . t and delta F . t are constant and feed nothing; A without them (jac_straight).

    A straight rod is inextensible along its axis and an axial delta F moves nothing, so the clamped
    test on the full system is singular at every s; it is decided on the ten unknowns left.
    """
    straight = frenet_system.subs(kF(s), 0).applyfunc(expand)
    for index in AXIAL:
        if any(straight[index, j] != 0 for j in range(straight.shape[1])):
            raise ValueError(f"unknown {JACOBI_UNKNOWNS[index]} is not constant on a straight rod")
        if any(straight[i, index] != 0 for i in range(straight.shape[0]) if i != index):
            raise ValueError(f"unknown {JACOBI_UNKNOWNS[index]} feeds the rest on a straight rod")
    kept = [i for i in range(straight.shape[0]) if i not in AXIAL]
    return straight.extract(kept, kept)


def jac_clamped(system):
    """The six clamped solutions at s = 0: w = 0, delta x = 0, (delta F, delta M) the unit vectors (jac_clamped)."""
    half = system.shape[0] // 2
    return Matrix.vstack(zeros(half, half), eye(half))
