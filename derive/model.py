"""Symbols, unknown functions and moving-basis vector algebra of the scaled Kirchhoff rod.

A vector is a 3x1 SymPy Matrix of its components in a moving orthonormal, right-handed basis
(the director basis d1, d2, d3 or the Frenet basis n, b, t).  Its derivative along the rod is the
derivative of the components plus the rotation of the basis: v' = dv/ds + omega x v.
"""
from sympy import Derivative, Function, Matrix, Symbol

s = Symbol("s", real=True)

# Material and loading
B = Function("B", real=True)  # bending stiffness B(s)
C = Function("C", real=True)  # twisting stiffness C(s)
M3 = Symbol("M_3", real=True)  # torsional moment, constant by (f)
Mt = Function("M_3", real=True)  # the torsional moment C (k3 - kh3) of a general law, M3(s): (f) gives its rate

# Director-basis unknowns: twist vector and force components
k1, k2, k3 = (Function(f"k_{i}", real=True) for i in (1, 2, 3))
f1, f2, f3 = (Function(f"f_{i}", real=True) for i in (1, 2, 3))

# Frenet description of the centerline
kF = Function("k_F", real=True)  # curvature
tau = Function("tau_F", real=True)  # torsion
xi = Function("xi", real=True)  # angle from the Frenet normal to d1 (def_xi)

# Constants of the branches
beta = Symbol("beta", real=True, nonzero=True)  # Lancret ratio k_F / tau_F (lan2)
K = Symbol("K", positive=True)  # curvature of a ring
A0, B0, C0 = Symbol("A_0", real=True), Symbol("B_0", real=True), Symbol("C_0", real=True)
c = Symbol("c", real=True)  # B k_F of the non-twisted planar branch (solk_F)
alpha = Symbol("alpha", real=True)  # angle between tangent and helix axis
theta = Function("theta", real=True)  # turning angle of the tangent about the helix axis

# Constant curvature and torsion of a circular helix (Blinha)
kappa0 = Symbol("k_F", real=True, nonzero=True)
tau0 = Symbol("tau_F", real=True, nonzero=True)

# Centerline position at s = 0 (X0)
x0 = Symbol("x_0", real=True)

# The Lancret branch off (sol1): u = B tau_F, w = M3 - u, and the constants of its integrals
u = Function("u", real=True)
w = Function("w", real=True)
lam = Symbol("lambda", positive=True)  # B = lambda u (M3 - u)^2
energy = Symbol("E", real=True)  # w'^2 = 2E + D/w - (1 + beta^2)/(lambda^2 w^2)
D = Symbol("D", real=True)
s0 = Symbol("s_0", real=True)  # where w is smallest, on the D = 0 closed form

UNKNOWNS = (k1, k2, k3, f1, f2, f3, kF, tau, xi, theta, u, w)
STIFFNESSES = (B, C)
MODEL_FUNCTIONS = frozenset(UNKNOWNS + STIFFNESSES)
MODEL_SYMBOLS = frozenset({s, M3, beta, K, A0, B0, C0, c, alpha, kappa0, tau0, x0, lam, energy, D, s0})

TANGENT = Matrix([0, 0, 1])  # d3 in the director basis, t in the (n, b, t) Frenet basis


def vector(*components):
    """A vector from its three components in a moving basis."""
    return Matrix(components)


def cross(u, v):
    """u x v for components in one right-handed orthonormal basis."""
    return u.cross(v)


def moving_derivative(v, rotation):
    """v' in a basis that rotates with the Darboux vector `rotation` (dis: d_i' = k x d_i)."""
    return v.applyfunc(lambda component: Derivative(component, s)) + cross(rotation, v)


def d(expr, order=1):
    """Unevaluated derivative with respect to arclength, printed with primes."""
    return Derivative(expr, (s, order))
