"""The Frenet frame, the twist angle xi and the twist vector in Frenet terms (def_xi, sf1-sf3, hel_k1-hel_k3)."""
from sympy import Derivative, Eq, Matrix, cos, sin

from .model import TANGENT, kF, k1, k2, k3, moving_derivative, s, tau, vector, xi
from .rewrite import pythagoras, solve_linear

NORMAL = vector(1, 0, 0)
BINORMAL = vector(0, 1, 0)


def def_xi():
    """Directors in the Frenet basis (n, b, t): column i holds d_i (def_xi)."""
    return Matrix([[cos(xi(s)), -sin(xi(s)), 0], [sin(xi(s)), cos(xi(s)), 0], [0, 0, 1]])


def frenet_rotation():
    """Darboux vector of the Frenet frame, k_F b + tau_F t, in the basis (n, b, t)."""
    return vector(0, kF(s), tau(s))


def sf1(rotation):
    """t' = k_F n (sf1): components of t' in (n, b, t)."""
    return moving_derivative(TANGENT, rotation).doit()


def sf2(rotation):
    """n' = -k_F t + tau_F b (sf2)."""
    return moving_derivative(NORMAL, rotation).doit()


def sf3(rotation):
    """b' = -tau_F n (sf3)."""
    return moving_derivative(BINORMAL, rotation).doit()


def _director_derivative(directors, rotation, i):
    return moving_derivative(directors[:, i], rotation).doit()


def hel_k1(directors, rotation):
    """k1 = d2' . d3 = k_F sin xi (hel_k1)."""
    value = _director_derivative(directors, rotation, 1).dot(directors[:, 2])
    return Eq(k1(s), pythagoras(value, xi(s)))


def hel_k2(directors, rotation):
    """k2 = d3' . d1 = k_F cos xi (hel_k2)."""
    value = _director_derivative(directors, rotation, 2).dot(directors[:, 0])
    return Eq(k2(s), pythagoras(value, xi(s)))


def hel_k3(directors, rotation):
    """k3 = d1' . d2 = xi' + tau_F (hel_k3)."""
    value = _director_derivative(directors, rotation, 0).dot(directors[:, 1])
    return Eq(k3(s), pythagoras(value, xi(s)))


def twist_rate(twist_law, director_twist):
    """xi' = M3 / C - tau_F: (hel_k3) solved for xi', with k3 from (k3)."""
    rate = Derivative(xi(s), s)
    return Eq(rate, solve_linear(director_twist.rhs - twist_law.rhs, rate))
