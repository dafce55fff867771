"""The paper's results re-asked under the general law M = B1 (k1 - kh1) d1 + B2 (k2 - kh2) d2 + C (k3 - kh3) d3.

Each row is decided in the general chain (kir1_c_gen)-(dif3r_gen): an identity proved symbolically, or
a counterexample constructed here and checked in the full component equations (a)-(c), (d_gen)-(f_gen)
with the stiffnesses left as unknown functions wherever the claim allows it.  Each judge takes `result`
(label -> derived object), so that a test can hand it a planted fault.
"""
from sympy import Derivative, Matrix, S, Symbol, cos, expand, sin

from derive.law import GENERAL_ROD, ConstitutiveLaw, kh3, specialize
from derive.model import B, C, K, M3, Mt, beta, f1, f2, f3, k1, k2, k3, kF, kappa0, s, tau, tau0, theta, xi
from derive.registry import SPECIALIZES_TO
from derive.registry import result as derived
from derive.rewrite import solve_linear

from .frames import apply_rates
from .theorems import _row
from .zero import all_zero, components

# the paper's rod with an intrinsic twist: isotropic, intrinsically straight in bending, any C and kh3
TWISTED_ROD = ConstitutiveLaw(B(s), B(s), C(s), S.Zero, S.Zero, kh3(s))


def _identity(expressions):
    """True / False / None: every expression zero, decided by a symbolic layer (a numeric 'zero' is None)."""
    test = all_zero(list(expressions))
    return None if test.zero is True and test.method.startswith("numeric") else test.zero


def _difference(general, paper):
    """Component differences of two results of the same kind (expressions, equations, vectors)."""
    return [g - p for g, p in zip(components(general), components(paper))]


def full_residuals(law, twist, force, angle_rates=None, result=derived):
    """(a)-(c) and (d_gen)-(f_gen) on `law` with director components `twist`, `force` (theta' from `angle_rates`)."""
    unknowns = dict(zip((k1(s), k2(s), k3(s), f1(s), f2(s), f3(s)), list(twist) + list(force)))
    residuals = []
    for label in ("a", "b", "c", "d_gen", "e_gen", "f_gen"):
        expr = specialize(result(label), law).subs(unknowns).doit()
        residuals.append(apply_rates(expr, angle_rates or {}).doit())
    return residuals


def frenet_moment(result=derived):
    """N = M . n, Bm = M . b, M3(s) = M . t: (kir1_c_gen) with (hel_k1)-(hel_k3), turned by (def_xi)."""
    twist = [result(label).rhs for label in ("hel_k1", "hel_k2")]
    moment = GENERAL_ROD.moment(twist + [S.Zero])
    return list(result("def_xi") * Matrix([moment[0], moment[1], Mt(s)]))


def total_derivative(expr, result=derived):
    """d/ds along an equilibrium: xi' from (twist_rate_gen), M3(s)' from (torsion_rate_gen)."""
    rates = {law.lhs: law.rhs for law in (result("twist_rate_gen"), result("torsion_rate_gen"))}
    return expr.diff(s).subs(rates)


def frenet_forces(result=derived):
    """F . n = -(Bm' + tau_F N), F . b = N' + k_F M3 - tau_F Bm: the moment balance on (n, b) (F2 of a general law)."""
    normal, binormal, twisting = frenet_moment(result)
    d = lambda expr: total_derivative(expr, result)
    return -(d(binormal) + tau(s) * normal), d(normal) + kF(s) * twisting - tau(s) * binormal


def g0_specializes(result=derived):
    """G0: on B1 = B2 = B, kh = 0 every step of the general chain is the paper's step."""
    checks = [(f"({general}) is ({paper})", _identity(_difference(specialize(result(general)), result(paper))))
              for general, paper in SPECIALIZES_TO.items()]
    return _row("G0 general chain specializes to the paper",
                "Each general step, with B1 = B2 = B, kh1 = kh2 = kh3 = 0 and M3(s) = M3 (what (f_gen) integrates to "
                "there), equals the paper's step of the same name; the paper's chain is that specialization.",
                checks, "symbolic")


def g1_frenet_form(result=derived):
    """G1: (dif1r_gen)-(dif3r_gen) are the force balance on (n, b, t) with the moment's Frenet components."""
    normal, binormal, twisting = frenet_moment(result)
    force_n, force_b = frenet_forces(result)
    d = lambda expr: total_derivative(expr, result)
    checks = [
        ("(torsion_rate_gen) is M3(s)' = k_F N", _identity([result("torsion_rate_gen").rhs - kF(s) * normal])),
        ("(dif1r_gen) is (F . b)' + tau_F (F . n)", _identity([result("dif1r_gen") - d(force_b) - tau(s) * force_n])),
        ("(dif2r_gen) is -(F . n)' - k_F f3 + tau_F (F . b)",
         _identity([result("dif2r_gen") + d(force_n) + kF(s) * f3(s) - tau(s) * force_b])),
        ("(dif3r_gen) is f3' - k_F (F . n)", _identity([result("dif3r_gen") - Derivative(f3(s), s) + kF(s) * force_n])),
        ("on the paper's rod N = 0, Bm = B k_F, M3(s) = M3", _identity(
            [specialize(normal), specialize(binormal) - B(s) * kF(s), specialize(twisting) - M3])),
        ("(dif1r_gen) holds xi on a general law (anisotropy or intrinsic curvature)", result("dif1r_gen").has(xi(s))),
    ]
    return _row("G1 general chain in Frenet components",
                "With N = M . n, Bm = M . b, M3(s) = M . t (xi kept): F . n = -(Bm' + tau_F N), "
                "F . b = N' + k_F M3 - tau_F Bm, and (dif1r_gen)-(dif3r_gen) are F' = 0 on b, n, t; M3' = k_F N, "
                "so the torsional moment is constant only where N = 0.", checks, "symbolic")


def _ring_witness(result=derived):
    """A ring with xi = 0 whose bending moment B2 (K - kh2) has the (ring) form, kh1 = 0, C kh3 = -M3, any B1."""
    from derive.model import A0, B0, C0

    moment = result("ring").rhs  # A0 cos Ks + B0 sin Ks + C0 / K^2, now the bending moment M . b
    law = ConstitutiveLaw(GENERAL_ROD.B1, GENERAL_ROD.B2, C(s), S.Zero, K - moment / GENERAL_ROD.B2, -M3 / C(s))
    force = [-moment.diff(s), K * M3, moment.diff(s, 2) / K]  # F . n = -Bm', F . b = K M3, f3 = Bm'' / K
    return law, [S.Zero, K, S.Zero], force, (A0, B0, C0)


def g2_ring(result=derived):
    """G2: the planar ring under the general law, and the condition that replaces (ring)."""
    normal, binormal, twisting = frenet_moment(result)
    d = lambda expr: total_derivative(expr, result)
    ring = {kF(s): K, tau(s): 0}
    on_ring = lambda label: result(label).subs(ring).doit()
    tension = solve_linear(on_ring("dif2r_gen"), f3(s))
    ring_n, ring_b = normal.subs(ring), binormal.subs(ring)
    law, twist, force, _ = _ring_witness(result)
    natural = ConstitutiveLaw(GENERAL_ROD.B1, GENERAL_ROD.B2, C(s), S.Zero, K, S.Zero)
    checks = [
        ("on k_F = K, tau_F = 0, (dif1r_gen) is N'' + K^2 N",
         _identity([on_ring("dif1r_gen") - (d(d(ring_n)) + K**2 * ring_n).subs(ring)])),
        ("(dif2r_gen) fixes f3 = Bm'' / K", _identity([tension - d(d(ring_b)).subs(ring) / K])),
        ("(dif3r_gen) is f3' + K Bm': with that f3, Bm''' + K^2 Bm' = 0",
         _identity([on_ring("dif3r_gen") - Derivative(f3(s), s) - K * d(ring_b).subs(ring)])),
        ("with xi = 0: N = -B1 kh1, Bm = B2 (K - kh2), and xi' = 0 makes M3(s) = -C kh3",
         _identity([ring_n.subs(xi(s), 0) + GENERAL_ROD.B1 * GENERAL_ROD.kh1,
                    ring_b.subs(xi(s), 0) - GENERAL_ROD.B2 * (K - GENERAL_ROD.kh2),
                    solve_linear(result("twist_rate_gen").rhs.subs(tau(s), 0), Mt(s)) + C(s) * GENERAL_ROD.kh3])),
        ("on the paper's rod Bm = B K: the condition is B''' + K^2 B' = 0 (ring)",
         _identity([specialize(ring_b) - B(s) * K, specialize(ring_n)])),
        ("xi = 0, B2 (K - kh2) of the (ring) form, kh1 = 0, C kh3 = -M3, any B1, B2: the full (a)-(f) hold "
         "with f3 = Bm''/K (the (f3per) of the bending moment)", _identity(full_residuals(law, twist, force, result=result))),
        ("kh2 = K, kh1 = kh3 = 0 (a naturally circular rod), any B1, B2, C: the full (a)-(f) hold with F = 0",
         _identity(full_residuals(natural, [S.Zero, K, S.Zero], [S.Zero] * 3, result=result))),
    ]
    return _row("G2 ring: the bending moment, not B, has the (ring) form",
                "k_F = K, tau_F = 0 is an equilibrium of the general law iff N'' + K^2 N = 0 and Bm''' + K^2 Bm' = 0 "
                "along xi' = kh3 + M3/C, M3' = K N, f3 = Bm''/K; with xi = 0 that is kh1 B1 harmonic, (C kh3)' = K B1 kh1 "
                "and B2 (K - kh2) = A0 cos Ks + B0 sin Ks + C0/K^2. The paper's (ring) condition on B is the case "
                "kh = 0: an intrinsic curvature kh2 = K makes the ring stress free on every B1, B2, C.", checks, "symbolic")


def _planar_counterexample():
    """k_F = 1 + s/10, xi = 0, F = 0 and M = M3 e_x fixed in the lab: the intrinsic strains that make it hold."""
    curvature = 1 + s / 10
    law = ConstitutiveLaw(GENERAL_ROD.B1, GENERAL_ROD.B2, C(s), M3 * sin(theta(s)) / GENERAL_ROD.B1, curvature,
                          -M3 * cos(theta(s)) / C(s))
    return law, [S.Zero, curvature, S.Zero], {theta: curvature}


def g3_planar(result=derived):
    """G3: the ring is the only planar equilibrium with constant M3 != 0, but not with a torsional moment M3(s)."""
    normal, _, twisting = frenet_moment(result)
    _, force_b = frenet_forces(result)
    planar_b = force_b.subs(tau(s), 0)
    law, twist, angle_rates = _planar_counterexample()
    residuals = full_residuals(law, twist, [S.Zero] * 3, angle_rates, result)
    torsional = expand(law.C * (twist[2] - law.kh3))
    checks = [
        ("on an intrinsically twisted isotropic rod (kh1 = kh2 = 0, any kh3, C), (p1_gen) is the paper's M3 k_F'",
         _identity([specialize(result("p1_gen"), TWISTED_ROD) - M3 * Derivative(kF(s), s)])),
        ("any law, tau_F = 0: (p1_gen) is (F . b)' with F . b = N' + k_F M3(s)",
         _identity([result("p1_gen") - total_derivative(planar_b, result).subs(tau(s), 0)])),
        ("M3(s) a nonzero constant forces N = 0 (M3' = k_F N), hence (k_F M3)' = 0: k_F constant",
         _identity([result("torsion_rate_gen").rhs - kF(s) * normal])),
        ("k_F = 1 + s/10, xi = 0, kh1 = M3 sin(theta)/B1, kh2 = k_F, kh3 = -M3 cos(theta)/C, F = 0, any B1, B2, C: "
         "the full (a)-(f) hold", _identity(residuals)),
        ("there the torsional moment is M3 cos(theta), not zero", _identity([torsional - M3 * cos(theta(s))])),
    ]
    return _row("G3 planar with M3 != 0: the ring only at constant M3",
                "Under any law, a planar equilibrium with a nonzero constant torsional moment is a ring (the paper's "
                "(p1) survives intrinsic twist); with intrinsic curvature M3(s) = M . t varies (M3' = k_F N) and "
                "non-circular planar equilibria with M3 != 0 exist: a counterexample is constructed and checked.",
                checks, "symbolic")


def natural_helix(curvature, torsion, bending_1=None, bending_2=None, twisting=None):
    """The rod whose intrinsic shape is the curve (k_F, tau_F) with xi = 0: kh = (0, k_F, tau_F), M = 0, F = 0."""
    law = ConstitutiveLaw(bending_1 if bending_1 is not None else GENERAL_ROD.B1,
                          bending_2 if bending_2 is not None else GENERAL_ROD.B2,
                          twisting if twisting is not None else C(s), S.Zero, curvature, torsion)
    return law, [S.Zero, curvature, torsion], [S.Zero] * 3


def anisotropic_helix(bending_1=None, bending_2=None, twisting=None):
    """A circular helix on kh = 0, xi = 0: only B2 and C enter, f = (0, k tau (C - B2), tau^2 (C - B2))."""
    bending_2 = bending_2 if bending_2 is not None else Symbol("B_2c", positive=True)
    twisting = twisting if twisting is not None else Symbol("C_c", positive=True)
    law = ConstitutiveLaw(bending_1 if bending_1 is not None else GENERAL_ROD.B1, bending_2, twisting)
    force = [S.Zero, kappa0 * tau0 * (twisting - bending_2), tau0**2 * (twisting - bending_2)]
    return law, [S.Zero, kappa0, tau0], force


def helix_conditions(law, curvature=kappa0, torsion=tau0, result=derived):
    """(b), (c), (f) on a circular helix with xi = 0, f1, f2, f3 eliminated by (e), (d), (a) (Blinha of a general law)."""
    force = [f1(s), f2(s), f3(s)]
    a, b, c, d, e, f = full_residuals(law, [S.Zero, curvature, torsion], force, result=result)
    values = {f1(s): solve_linear(e, f1(s))}
    values[f2(s)] = solve_linear(d.subs(values), f2(s))
    values[f3(s)] = solve_linear(a.subs(values).doit(), f3(s))
    return [expand(r.subs(values).doit()) for r in (b, c, f)]


def g4_circular_helix(result=derived):
    """G4: circular helices under the general law."""
    residual = specialize(result("Blinha_gen"), TWISTED_ROD)
    bending_moment = GENERAL_ROD.B2 * (kappa0 - GENERAL_ROD.kh2)
    torsional = GENERAL_ROD.C * (tau0 - GENERAL_ROD.kh3)
    straight_in_d1 = ConstitutiveLaw(GENERAL_ROD.B1, GENERAL_ROD.B2, C(s), S.Zero, GENERAL_ROD.kh2, GENERAL_ROD.kh3)
    law, twist, force = anisotropic_helix()
    varying = ConstitutiveLaw(law.B1, 1 + s / 10, law.C)
    checks = [
        ("intrinsic twist only (kh1 = kh2 = 0, any kh3, C, xi): (Blinha_gen) is -2 k_F tau_F B' (B constant needed)",
         _identity([residual + 2 * kappa0 * tau0 * Derivative(B(s), s)])),
        ("xi = 0, kh1 = 0, any B1, B2, C, kh2, kh3: with f from (e), (d), (a), (b), (c), (f) are -2 tau m' + k t', "
         "(m''' + (k^2 - tau^2) m' + k tau t') / k and t' for m = B2 (k_F - kh2), t = C (tau_F - kh3): zero iff m, t "
         "are constant", _identity([x - y for x, y in zip(helix_conditions(straight_in_d1, result=result), [
             -2 * tau0 * bending_moment.diff(s) + kappa0 * torsional.diff(s),
             (bending_moment.diff(s, 3) + (kappa0**2 - tau0**2) * bending_moment.diff(s)
              + kappa0 * tau0 * torsional.diff(s)) / kappa0,
             torsional.diff(s)])])),
        ("kh = 0, xi = 0, B2 and C constant, B1 any function: the full (a)-(f) hold", _identity(full_residuals(law, twist, force,
                                                                                                             result=result))),
        ("the same with B2 = 1 + s/10 fails", _identity(full_residuals(varying, twist, force, result=result)) is False),
        ("kh = (0, k_F, tau_F) (a naturally helical rod), any B1, B2, C: the full (a)-(f) hold with F = 0",
         _identity(full_residuals(*natural_helix(kappa0, tau0), result=result))),
    ]
    return _row("G4 circular helix: not only for constant B",
                "The paper's (Blinha) survives an intrinsic twist; with xi = 0, kh1 = 0 a circular helix holds iff the "
                "bending moment B2 (k_F - kh2) and the torsional moment C (tau_F - kh3) are constant, whatever B1: so it "
                "fails for anisotropic rods (B1 may vary) and for intrinsically curved ones (a naturally helical rod is "
                "stress free in its shape on every B1, B2, C).", checks, "symbolic")


def g5_lancret(result=derived):
    """G5: generalized helices under the general law."""
    torsion = Symbol("m", positive=True) / GENERAL_ROD.B2  # tau_F = M3 / B2 with M3 = m
    free = ConstitutiveLaw(GENERAL_ROD.B1, GENERAL_ROD.B2, GENERAL_ROD.B2)
    stiffer = ConstitutiveLaw(GENERAL_ROD.B1, 1 + s / 10, 2 * (1 + s / 10))
    helix = [S.Zero, beta * torsion, torsion]
    other = [S.Zero, beta * torsion.subs(GENERAL_ROD.B2, 1 + s / 10), torsion.subs(GENERAL_ROD.B2, 1 + s / 10)]
    lancret = tau(s)  # any torsion
    checks = [
        *[(f"intrinsic twist only: ({general}) is the paper's ({paper}), any C and kh3",
           _identity(_difference(specialize(result(general), TWISTED_ROD), result(paper))))
          for general, paper in (("dif1r_gen", "dif1r"), ("dif2r_gen", "dif2r"), ("dif3r_gen", "dif3r"))],
        ("every Lancret curve k_F = beta tau_F(s) is the stress-free shape of the rod with kh = (0, beta tau_F, tau_F), "
         "any B1, B2, C", _identity(full_residuals(*natural_helix(beta * lancret, lancret), result=result))),
        ("kh = 0, xi = 0, C = B2, any B1, B2: tau_F = m/B2, k_F = beta m/B2 holds free standing",
         _identity(full_residuals(free, helix, [S.Zero] * 3, result=result))),
        ("the same with C = 2 B2 fails", _identity(full_residuals(stiffer, other, [S.Zero] * 3, result=result)) is False),
    ]
    return _row("G5 Lancret helices under the general law",
                "Intrinsic twist leaves (dif_1)-(dif_3), hence all of the paper's Lancret results, unchanged (C and kh3 "
                "enter xi' only); intrinsic curvature makes every generalized helix (every curve) an equilibrium; an "
                "anisotropic straight rod with xi = 0 keeps the free-standing helices tau_F = M3/B2 where C = B2.",
                checks, "symbolic")


GENERAL = (g0_specializes, g1_frenet_form, g2_ring, g3_planar, g4_circular_helix, g5_lancret)


def check_general():
    return [judge() for judge in GENERAL]
