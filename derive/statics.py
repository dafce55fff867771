"""Component equations (a)-(f) and (k3) from the vector statics (kir1_a)-(kir1_c), (dis), (F)."""
from sympy import Add, Derivative, Eq, collect

from .law import PAPER_ROD
from .model import M3, TANGENT, Mt, cross, f1, f2, f3, k1, k2, k3, moving_derivative, s, vector
from .rewrite import solve_linear


def F():
    """The force in the director basis, F = f1 d1 + f2 d2 + f3 d3 (F)."""
    return vector(f1(s), f2(s), f3(s))


def dis():
    """The twist vector k = k1 d1 + k2 d2 + k3 d3 that turns the directors, d_i' = k x d_i (dis)."""
    return vector(k1(s), k2(s), k3(s))


def kir1_c(twist, law=PAPER_ROD):
    """Constitutive law M = B k1 d1 + B k2 d2 + C k3 d3 (kir1_c); on a general `law` (kir1_c_gen)."""
    return vector(*law.moment(twist))


def kir1_a(force, twist):
    """Force balance F' = 0, with F' taken in the moving director basis (kir1_a)."""
    return moving_derivative(force, twist)


def kir1_b(moment, force, twist):
    """Moment balance M' - F x d3 = 0 in the director basis (kir1_b)."""
    return moving_derivative(moment, twist) - cross(force, TANGENT)


def eq_a(force_balance):
    """(kir1_a) projected on d1 (a)."""
    return force_balance[0]


def eq_b(force_balance):
    """(kir1_a) projected on d2 (b)."""
    return force_balance[1]


def eq_c(force_balance):
    """(kir1_a) projected on d3 (c)."""
    return force_balance[2]


def eq_d(moment_balance):
    """(kir1_b) projected on d1 (d)."""
    return collect(moment_balance[0], k2(s) * k3(s))


def eq_e(moment_balance):
    """(kir1_b) projected on d2 (e)."""
    return collect(moment_balance[1], k1(s) * k3(s))


def eq_f(moment_balance):
    """(kir1_b) projected on d3 (f)."""
    return moment_balance[2]


def _torsion_parts(component_f):
    """(f) as (C (k3 - kh3))' + coupling: the derivative of the torsional moment and the rest."""
    exact = [term for term in Add.make_args(component_f) if isinstance(term, Derivative)]
    if len(exact) != 1:
        raise ValueError(f"(f) is expected as a derivative plus coupling terms, got {component_f}")
    return exact[0], component_f - exact[0]


def torsional_moment(component_f):
    """First integral of (f): (C k3)' = 0 gives C k3 = M3, a constant; where (f) couples bending and
    twist (anisotropy, intrinsic curvature) the torsional moment is a function M3(s) (torsion_gen)."""
    exact, coupling = _torsion_parts(component_f)
    return Eq(exact.expr, M3 if coupling == 0 else Mt(s))


def torsion_rate(component_f):
    """M3(s)' from (f): M3' = k2 M1 - k1 M2, zero on the paper's rod (torsion_gen)."""
    exact, coupling = _torsion_parts(component_f)
    return Eq(Derivative(torsional_moment(component_f).rhs, s), -coupling)


def k3_law(component_f):
    """Twist density k3 = M3 / C (k3)."""
    law = torsional_moment(component_f)
    return Eq(k3(s), solve_linear(law.lhs - law.rhs, k3(s)))
