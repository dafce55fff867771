"""The paper's numbered equations as printed, one entry per \\label, misprints included.

Built directly as SymPy (no strings are parsed).  Each checkable entry is compared with the step of
the same label in the derivation; `factor` states a nonzero factor between the printed and the
derived form (printed = factor x derived), and `note` says why it is there.
"""
from dataclasses import dataclass

from sympy import Eq, Function, Matrix, cos, sin

from .model import A0, B, B0, C, C0, K, M3, beta, c, d, f1, f2, f3, k1, k2, k3, kF, kappa0, s, tau, tau0, x0, xi

EQUATION, NOT_CHECKABLE, ALIAS = "equation", "not-checkable", "alias"

# Symbol printed in (sf3) that the paper never defines (the torsion is tau_F everywhere else).
tau_f = Function("tau_f", real=True)


@dataclass(frozen=True)
class Printed:
    label: str
    kind: str
    printed: object = None
    factor: object = 1
    note: str = ""
    twin: str = ""


def _eq(label, printed, factor=1, note=""):
    return Printed(label, EQUATION, printed, factor, note)


def _given(label, note, printed=None):
    return Printed(label, NOT_CHECKABLE, printed, note=note)


def _alias(label, twin):
    return Printed(label, ALIAS, twin=twin, note=f"second label on the row of ({twin})")


_B, _C, _kF, _tau, _xi = B(s), C(s), kF(s), tau(s), xi(s)
_f1, _f2, _f3, _k1, _k2, _k3 = f1(s), f2(s), f3(s), k1(s), k2(s), k3(s)
_twist_rate = d(_xi) + _tau
_binormal_force = M3 * _kF - _B * _kF * _tau

PRINTED = (
    _given("def_xi", "definition of the twist angle xi between directors and Frenet frame",
           Matrix([[cos(_xi), -sin(_xi), 0], [sin(_xi), cos(_xi), 0], [0, 0, 1]])),
    _given("kir1_a", "postulate of the model: balance of forces"),
    _given("kir1_b", "postulate of the model: balance of moments"),
    _given("kir1_c", "postulate of the model: linear constitutive law"),
    _given("convert", "definition of the scaled variables: s L, F EI/L^2, M EI/L, k/L"),
    _given("dis", "definition of the twist vector"),
    _given("F", "definition of the force components"),
    _eq("a", d(_f1) - _f2 * _k3 + _f3 * _k2),
    _eq("b", d(_f2) + _f1 * _k3 - _f3 * _k1),
    _eq("c", d(_f3) - _f1 * _k2 + _f2 * _k1),
    _eq("d", d(_B * _k1) + (_C - _B) * _k2 * _k3 - _f2),
    _eq("e", d(_B * _k2) - (_C - _B) * _k1 * _k3 + _f1),
    _eq("f", d(_C * _k3)),
    _eq("k3", Eq(_k3, M3 / _C)),
    _eq("hel_k1", Eq(_k1, _kF * sin(_xi))),
    _eq("hel_k2", Eq(_k2, _kF * cos(_xi))),
    _eq("hel_k3", Eq(_k3, d(_xi) + _tau)),
    _eq("dif_1", d(M3 * _kF - _B * _kF * _tau) - d(_B * _kF) * _tau),
    _eq("dif_2", d(_B * _kF, 2) + _kF * _tau * (M3 - _B * _tau) - _f3 * _kF),
    _eq("dif_3", d(_B * _kF) * _kF + d(_f3)),
    _eq("p1", M3 * d(_kF)),
    _eq("p2", d(_B * _kF, 2) - _f3 * _kF),
    _eq("p3", d(_B * _kF) * _kF + d(_f3)),
    _eq("eqBaux", d(d(_B, 2) + K**2 * _B)),
    _eq("eqB", Eq(d(_B, 2) + K**2 * _B, C0)),
    _eq("ring", Eq(_B, A0 * cos(K * s) + B0 * sin(K * s) + C0 / K**2),
        note="A_0, B_0, C_0 are integration constants, not values of the stiffnesses"),
    _eq("f3", Eq(_f3, d(_B * _kF, 2) / _kF)),
    _eq("NLeq", _kF * d(_B * _kF, 3) - d(_kF) * d(_B * _kF, 2) + _kF**3 * d(_B * _kF)),
    _eq("eqB2", d(d(_B, 2) + K**2 * _B)),
    _eq("f3per", Eq(_f3, -K**2 * (A0 * cos(K * s) + B0 * sin(K * s)))),
    _eq("solk_F", Eq(_kF, c / _B), note="the printed 'Constant' is written c"),
    _given("fig1", "figure"),
    _given("lan2", "assumption: Lancret helices, k_F = beta tau_F with beta a nonzero constant",
           Eq(_kF, beta * _tau)),
    _eq("eq_B1", d(_tau) * (M3 - _B * _tau) - 2 * _tau * d(_B * _tau)),
    _eq("f3_2", Eq(_f3, d(_B * _tau, 2) / _tau + _tau * (M3 - _B * _tau))),
    _eq("eq_B2", d(_B * _tau, 3) / _tau - d(_B * _tau, 2) * d(_tau) / _tau**2
        + (beta**2 + 1) * _tau * d(_B * _tau),
        note="(eq_B1) was subtracted, as the paper says"),
    _eq("sol1", d(_B * _tau)),
    _eq("aux5", d(_tau) * (M3 - _B * _tau)),
    _eq("tf_1", Eq(_tau, M3 / _B)),
    _eq("f3Zero", Eq(_f3, 0)),
    _eq("kf_1", Eq(_kF, beta * M3 / _B)),
    _eq("F_frenet", Matrix([_f1 * cos(_xi) - _f2 * sin(_xi), _f1 * sin(_xi) + _f2 * cos(_xi), _f3]),
        note="components on n, b, t"),
    _eq("F2", Matrix([-d(_B * _kF), _kF * (M3 - _B * _tau), _f3]), note="components on n, b, t"),
    _eq("Blinha", 2 * kappa0 * tau0 * d(_B), factor=-1,
        note="the paper writes the equation times -1; k_F, tau_F are the helix's constants"),
    _eq("sf1", Matrix([_kF, 0, 0]), note="components of t' on n, b, t"),
    _eq("sf2", Matrix([0, _tau, -_kF]), note="components of n' on n, b, t"),
    _eq("sf3", Matrix([-tau_f(s), 0, 0]), note="components of b' on n, b, t"),
    _given("r1", "data: bending stiffness of Fig. 2a", Eq(_B, 1)),
    _given("r2", "data: bending stiffness of Fig. 2b", Eq(_B, 1 + 7 * s / 1000)),
    _given("r3", "data: bending stiffness of Fig. 2c", Eq(_B, 1 + sin(4 * s / 100 + 2) / 10)),
    _given("fig2", "figure"),
    _eq("X0", Eq(x0, kF(0) * B(0) ** 2 / (M3**2 + kF(0) ** 2 * B(0) ** 2)),
        note="the paper's middle term 1/k_1(0) names the projected curvature k_1, "
             "not the twist component k_1 of (hel_k1)"),
    _alias("es1_r", "ar"),
    _eq("ar", d(_f1) - _f2 * _twist_rate + _f3 * _kF * cos(_xi)),
    _eq("br", d(_f2) + _f1 * _twist_rate - _f3 * _kF * sin(_xi)),
    _eq("cr", d(_f3) - _f1 * _kF * cos(_xi) + _f2 * _kF * sin(_xi)),
    _eq("dr", d(_B * _kF * sin(_xi)) + (_C - _B) * _kF * cos(_xi) * _twist_rate - _f2),
    _eq("er", d(_B * _kF * cos(_xi)) - (_C - _B) * _kF * sin(_xi) * _twist_rate + _f1),
    _eq("fr", d(_C * _twist_rate)),
    _alias("fs", "f1r"),
    _eq("f1r", Eq(_f1, -d(_B * _kF) * cos(_xi) + _binormal_force * sin(_xi))),
    _eq("f2r", Eq(_f2, d(_B * _kF) * sin(_xi) + _binormal_force * cos(_xi))),
    _eq("eq_A", (-d(_B * _kF, 2) - _tau * _binormal_force + _f3 * _kF) * cos(_xi)
        + (d(_binormal_force) - _tau * d(_B * _kF)) * sin(_xi)),
    _eq("eq_B", (d(_B * _kF, 2) + _tau * _binormal_force - _f3 * _kF) * sin(_xi)
        + (d(_binormal_force) - _tau * d(_B * _kF)) * cos(_xi)),
    _eq("dif1r", d(_binormal_force) - d(_B * _kF) * _tau),
    _eq("dif2r", d(_B * _kF, 2) + _kF * _tau * (M3 - _B * _tau) - _f3 * _kF),
    _eq("dif3r", d(_B * _kF) + d(_f3)),
)

BY_LABEL = {entry.label: entry for entry in PRINTED}

# The paper's sections, each named with the label that opens it.
SECTIONS = (
    ("def_xi", "The static Kirchhoff equations"),
    ("p1", "Planar solutions of inhomogeneous rods"),
    ("lan2", "Helical solutions of inhomogeneous rods"),
    ("es1_r", "Appendix A: the differential equations for the curvature and torsion"),
)


def section_of(label):
    """Title of the paper's section that holds `label`."""
    order = [entry.label for entry in PRINTED]
    starts = [(order.index(first), title) for first, title in SECTIONS]
    position = order.index(label)
    return [title for start, title in starts if start <= position][-1]
