"""The stability of a closed rod: the second variation under rotations of the frame (not in the paper).

A closed rod's energy E = int W(k) ds, W = (B k1^2 + B k2^2 + C k3^2)/2, is stationary among frames
whose tangents close, int d3 ds = 0; the internal force F is the multiplier of that constraint, so
an equilibrium is a stationary point of the Lagrangian int (W - F . d3) ds. The frame is turned by
exp(eps w x) (to second order, delta d_i = w x d_i); the second-order part of the Lagrangian is the
quadratic form q(w, w') that decides stability on the perturbations with int w x d3 ds = 0 (the
linearised closure). Written on the Frenet frame (which closes on a closed planar curve even when
the material frame does not) xi drops out, as in (jac_frenet). For the homogeneous twisted ring the
Fourier modes decouple and each mode's threshold M3 R / B comes out of a 3 x 3 determinant.
"""
from sympy import (Eq, Function, I, Matrix, Symbol, cos, exp, expand, factor, hessian, integrate,
                   pi, simplify, sin, solve, symbols, zeros)

from .jacobi import ROTATION, Fb, Fn, eps
from .model import B, C, C0, K, M3, TANGENT, cross, f1, f2, f3, k1, k2, k3, kF, moving_derivative, s, tau, vector, xi
from .rewrite import pythagoras

u = vector(*(Function(f"u_{i}", real=True)(s) for i in (1, 2, 3)))  # w on the Frenet basis (n, b, t)
mode = Symbol("k", integer=True)  # Fourier mode exp(i k s / R) of the ring
spin = Symbol("c_spin", real=True)  # the angle rate of a turn of the frame about the tangent


def _order(expr, n):
    """The coefficient of eps^n / n! (the n-th eps-derivative at eps = 0), expanded."""
    return expr.applyfunc(lambda e: expand(e.diff(eps, n).subs(eps, 0).doit()))


def closed_directors():
    """Directors turned by exp(eps w x), to second order: d_i + eps w x d_i + eps^2/2 w x (w x d_i) (closed_directors)."""
    unit = Matrix.eye(3)
    return Matrix.hstack(*[unit[:, i] + eps * cross(ROTATION, unit[:, i])
                           + eps ** 2 / 2 * cross(ROTATION, cross(ROTATION, unit[:, i])) for i in range(3)])


def closed_strain(directors, twist, first_order):
    """k_i = d_{i+1}' . d_{i+2} of the turned frame to second order (closed_strain); its first order is (jac_strain)."""
    rates = [moving_derivative(directors[:, i], twist).doit() for i in range(3)]
    strain = vector(rates[1].dot(directors[:, 2]), rates[2].dot(directors[:, 0]), rates[0].dot(directors[:, 1])).applyfunc(expand)
    series = strain.subs(eps, 0) + eps * _order(strain, 1) + eps ** 2 / 2 * _order(strain, 2)
    if expand(strain.subs(eps, 0) - twist) != zeros(3, 1):
        raise ValueError("the unturned frame does not have the strains k")
    if expand(_order(strain, 1) - first_order) != zeros(3, 1):
        raise ValueError("the first-order strain disagrees with (jac_strain)")
    return series


def closed_lagrangian(constitutive, strain, directors, force):
    """Density W(k) - F . d3 of the Lagrangian of a closed rod, along the turned frame (closed_lagrangian).

    W = k . M(k) / 2 with M from (kir1_c) (linear in k), F from (F) the multiplier of int d3 ds = 0.
    """
    energy = expand(vector(k1(s), k2(s), k3(s)).dot(constitutive) / 2)
    along = energy.subs({k1(s): strain[0], k2(s): strain[1], k3(s): strain[2]}, simultaneous=True)
    return along - force.dot(directors[:, 2])


def closed_stationarity(lagrangian, moment, force_moment_balance):
    """First order: the density is (M . w)' minus w . (M' - F x d3), so (kir1_b) is the stationarity (closed_stationarity).

    Returns the Euler-Lagrange expression (the coefficient of w after integrating by parts).
    """
    first = _order(Matrix([lagrangian]), 1)[0]
    boundary = sum(moment[i] * ROTATION[i] for i in range(3)).diff(s)
    euler_lagrange = vector(*(expand(first - boundary).coeff(ROTATION[i]) for i in range(3)))
    rest = expand(first - boundary - sum(euler_lagrange[i] * ROTATION[i] for i in range(3)))
    if rest != 0:
        raise ValueError(f"the first variation is not w . (...) plus a total derivative: {rest}")
    if expand(euler_lagrange + force_moment_balance.doit()) != zeros(3, 1):
        raise ValueError("the closed rod's stationarity is not the moment balance (kir1_b)")
    return euler_lagrange


def closed_second_variation(lagrangian):
    """q(w, w'): the eps^2 part (second eps-derivative) of the Lagrangian density, on the directors (closed_second_variation)."""
    return _order(Matrix([lagrangian]), 2)[0]


def closed_frenet(second, directors, k1_law, k2_law, twist_law, frenet_force, twist_rate):
    """q written for w = R^T u, u on (n, b, t), R from (def_xi); xi drops out (isotropic bending) (closed_frenet)."""
    turned = directors.T * u
    (force,) = solve([frenet_force[0] - Fn(s), frenet_force[1] - Fb(s)], [f1(s), f2(s)], dict=True)
    force = {name: pythagoras(value, xi(s)) for name, value in force.items()}
    state = {k1_law.lhs: k1_law.rhs, k2_law.lhs: k2_law.rhs, k3(s): twist_law.rhs, **force}
    frenet = second.subs(dict(zip(ROTATION, turned))).doit().subs(state)
    frenet = frenet.subs(twist_rate.lhs, twist_rate.rhs)
    frenet = pythagoras(expand(frenet), xi(s))
    if frenet.has(xi(s)):
        raise ValueError("the twist angle survives in the Frenet-frame second variation")
    return frenet


def state_vector():
    """z = (u, u'): what the density matrix acts on."""
    return Matrix(list(u) + [x.diff(s) for x in u])


def closed_density_matrix(frenet):
    """H (6 x 6, symmetric) with q = z^T H z, z = (u, u') (closed_density_matrix)."""
    placeholders = symbols("z_0:6", real=True)
    flat = frenet.subs(dict(zip(reversed(state_vector()), reversed(placeholders))))
    matrix = hessian(flat, placeholders).applyfunc(lambda e: expand(e / 2))
    if expand(flat - (Matrix(placeholders).T * matrix * Matrix(placeholders))[0]) != 0:
        raise ValueError("q is not a quadratic form in (u, u')")
    return matrix


def closed_constraint(directors):
    """First order of int d3 ds = 0: int w x d3 ds = 0, written with u on (n, b, t): int u x t ds = 0 (closed_constraint)."""
    change = _order(directors[:, 2], 1)
    if expand(change - cross(ROTATION, TANGENT)) != zeros(3, 1):
        raise ValueError("the first-order change of d3 is not w x d3")
    return cross(u, TANGENT)  # R (w x e3) = (R w) x (R e3) and R e3 = e3


def closed_jacobi_operator(density):
    """J u = H_uu u + H_uu' u' - (H_u'u u + H_u'u' u')': half the Euler-Lagrange expression of q (closed_jacobi_operator)."""
    z = state_vector()
    q = (z.T * density * z)[0]
    return vector(*(expand((q.diff(x) - q.diff(x.diff(s)).diff(s)) / 2) for x in u))


def _frenet_rates(frenet_rotation, force):
    """Rules of an equilibrium on (n, b, t): F' = 0 in space, M' = F x t, M = B k_F b + M3 t."""
    force_rate = -cross(frenet_rotation, force)
    rules = {Fn(s).diff(s): force_rate[0], Fb(s).diff(s): force_rate[1], f3(s).diff(s): force_rate[2]}
    return rules


def _equilibrium(expr, frenet_rotation, moment_law):
    """Reduce expr with F' = 0 in space (on Fn, Fb, f3), then the moment balance solved for B' and Fb."""
    force = vector(Fn(s), Fb(s), f3(s))
    expr = expr.subs(_frenet_rates(frenet_rotation, force))
    bending_rate = solve(moment_law[0], B(s).diff(s))[0]
    expr = expand(expr.subs(B(s).diff(s, 2), bending_rate.diff(s)).subs(B(s).diff(s), bending_rate))
    expr = expand(expr.subs(_frenet_rates(frenet_rotation, force)).subs(B(s).diff(s), bending_rate))
    return expand(expr.subs(Fb(s), solve(moment_law[1], Fb(s))[0]))


def _frenet_moment_balance(frenet_rotation):
    """M' + t x F = 0 on (n, b, t), M = B k_F b + M3 t (components n and b; t is M3' = 0)."""
    moment = vector(0, B(s) * kF(s), M3)
    force = vector(Fn(s), Fb(s), f3(s))
    balance = moving_derivative(moment, frenet_rotation) + cross(TANGENT, force)
    return [expand(balance[1].doit()), expand(balance[0].doit())]  # (B k_F)' + Fn, then the n component


def closed_rigid_modes(operator, constraint, frenet_rotation):
    """A rotation fixed in space (u' = -omega x u) gives J u = t x (u x F): a multiple of the
    constraint's gradient, so it is a zero mode of the constrained form (closed_rigid_modes)."""
    rates = {x.diff(s): r for x, r in zip(u, -cross(frenet_rotation, u))}
    second = {x.diff(s, 2): r.diff(s) for x, r in zip(u, -cross(frenet_rotation, u))}
    applied = operator.subs(second).subs(rates).doit().subs(rates)
    force = vector(Fn(s), Fb(s), f3(s))
    multiplier = cross(u, force)  # the space vector Omega x F: constant along the rod
    gradient = cross(TANGENT, multiplier)
    if expand(constraint.dot(multiplier) - u.dot(cross(TANGENT, multiplier))) != 0:
        raise ValueError("t x mu is not the gradient of mu . (u x t)")
    balance = _frenet_moment_balance(frenet_rotation)
    residual = (applied - gradient).applyfunc(lambda e: _equilibrium(e, frenet_rotation, balance))
    if residual != zeros(3, 1):
        raise ValueError(f"a rigid rotation is not a zero mode: {residual}")
    return gradient


def closed_spin_mode(operator, constraint, density, frenet_rotation):
    """u = c t, c constant (the frame turned about the tangent): q = 0, J u = 0 and u x t = 0 (closed_spin_mode)."""
    turn = {u[0]: 0, u[1]: 0, u[2]: spin}
    z = state_vector()
    q = (z.T * density * z)[0].subs(turn).doit()
    applied = operator.subs(turn).doit()
    balance = _frenet_moment_balance(frenet_rotation)
    applied = applied.applyfunc(lambda e: _equilibrium(e, frenet_rotation, balance))
    if expand(q) != 0 or applied != zeros(3, 1) or constraint.subs(turn) != zeros(3, 1):
        raise ValueError("the spin about the tangent is not a zero mode")
    return applied


# The homogeneous twisted ring: k_F = K = 1/R, tau_F = 0, B and C constant.
Bh, Ch = symbols("B_h C_h", positive=True)  # the constant stiffnesses of the homogeneous ring


def closed_ring_density(density, curvature, stiffness, tension, frenet_force):
    """H on the homogeneous ring: (ring) with A0 = B0 = 0 (B = C0/K^2 =: B_h), Fn, Fb from (F2), f3 from (f3per) (closed_ring_density)."""
    homogeneous = {symbol: 0 for symbol in stiffness.rhs.free_symbols if str(symbol) in ("A_0", "B_0")}
    bending = stiffness.rhs.subs(homogeneous)
    values = {Fn(s): frenet_force[0], Fb(s): frenet_force[1], f3(s): tension.rhs.subs(homogeneous)}
    ring = density.subs(values).subs({B(s): bending, kF(s): curvature.rhs, tau(s): 0, C(s): Ch}).doit()
    return ring.subs(C0, Bh * K ** 2).applyfunc(expand)


def closed_ring_modes(ring_density):
    """Per-mode matrix H_k = Z^H H Z, Z = (I; i k K I), for u = u_k exp(i k K s) (closed_ring_modes)."""
    lift = Matrix.vstack(Matrix.eye(3), I * mode * K * Matrix.eye(3))
    return (lift.H * ring_density * lift).applyfunc(lambda e: expand(simplify(e)))


def closed_ring_constraint(constraint, curvature):
    """int u x t ds over the ring for u = e_j exp(i k K s), in space (n = (-sin, cos, 0), b = e_z) (closed_ring_constraint).

    Zero for every |k| >= 2: those modes are admissible as they are; only k = 0, +-1 meet the constraint.
    """
    angle = curvature.rhs * s
    frame = Matrix([[-sin(angle), 0, cos(angle)], [cos(angle), 0, sin(angle)], [0, 1, 0]])  # columns n, b, t
    rows = []
    for j in range(3):
        unit = vector(*[1 if i == j else 0 for i in range(3)])
        density = frame * constraint.subs(dict(zip(u, unit * exp(I * mode * angle))))
        rows.append(density.applyfunc(lambda e: simplify(integrate(e.rewrite(exp), (s, 0, 2 * pi / K)))))
    return Matrix.hstack(*rows)


def closed_ring_thresholds(modes):
    """det H_k = 0 solved for M3 R / B_h, R = 1/K: the smallest positive root of each mode k (closed_ring_thresholds)."""
    ratio = Symbol("m", positive=True)  # M3 R / B_h
    determinant = factor(expand(modes.det().subs(M3, ratio * Bh * K)))
    roots = [r for r in solve(determinant, ratio) if r.free_symbols <= {mode}]
    if not roots:
        raise ValueError(f"no threshold root of det H_k: {determinant}")
    trial = {r: r.subs(mode, 2) for r in roots}
    return Eq(Symbol("m_k", positive=True), min(roots, key=lambda r: float(trial[r])))


def closed_michell(thresholds):
    """The smallest threshold over k >= 2 (increasing in k): Michell's M3 R / B = sqrt(3), whatever C (closed_michell)."""
    rate = simplify(thresholds.rhs.diff(mode))
    if simplify(rate.subs(mode, Symbol("x", nonnegative=True) + 2)).is_positive is not True:
        raise ValueError(f"the mode thresholds do not increase with k: {rate}")
    return Eq(Symbol("m_c", positive=True), simplify(thresholds.rhs.subs(mode, 2)))
