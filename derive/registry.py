"""The derivation as an ordered chain of named steps, read top to bottom like the paper.

Each row is (label, inputs, rule, step): `step` is called with the results of `inputs`.  Labels are
the paper's `\\label`s; the few steps the paper does in prose carry descriptive names.
"""
from dataclasses import dataclass
from functools import cache

from . import appendix, closed, elastica, frenet, helical, inverse, jacobi, lancret, law, planar, statics

CHAIN = (
    # Vector statics and the component equations (Sec. II)
    ("F", (), "definition: F = f1 d1 + f2 d2 + f3 d3", statics.F),
    ("dis", (), "definition: d_i' = k x d_i with k = k1 d1 + k2 d2 + k3 d3", statics.dis),
    ("kir1_c", ("dis",), "constitutive law", statics.kir1_c),
    ("kir1_a", ("F", "dis"), "F' = 0, derivative in the moving basis (components' + k x F)", statics.kir1_a),
    ("kir1_b", ("kir1_c", "F", "dis"), "M' - F x d3 = 0, derivative in the moving basis", statics.kir1_b),
    ("a", ("kir1_a",), "project on d1", statics.eq_a),
    ("b", ("kir1_a",), "project on d2", statics.eq_b),
    ("c", ("kir1_a",), "project on d3", statics.eq_c),
    ("d", ("kir1_b",), "project on d1", statics.eq_d),
    ("e", ("kir1_b",), "project on d2", statics.eq_e),
    ("f", ("kir1_b",), "project on d3", statics.eq_f),
    ("k3", ("f",), "integrate once (C k3 = M3), solve for k3", statics.k3_law),
    # Frenet description
    ("def_xi", (), "definition: directors = Frenet frame turned by xi about t", frenet.def_xi),
    ("frenet_rotation", (), "definition: Darboux vector k_F b + tau_F t of the Frenet frame", frenet.frenet_rotation),
    ("sf1", ("frenet_rotation",), "t' = omega x t", frenet.sf1),
    ("sf2", ("frenet_rotation",), "n' = omega x n", frenet.sf2),
    ("sf3", ("frenet_rotation",), "b' = omega x b", frenet.sf3),
    ("hel_k1", ("def_xi", "frenet_rotation"), "k1 = d2' . d3", frenet.hel_k1),
    ("hel_k2", ("def_xi", "frenet_rotation"), "k2 = d3' . d1", frenet.hel_k2),
    ("hel_k3", ("def_xi", "frenet_rotation"), "k3 = d1' . d2", frenet.hel_k3),
    ("twist_rate", ("k3", "hel_k3"), "solve (hel_k3) for xi', k3 from (k3)", frenet.twist_rate),
    # Appendix A
    ("ar", ("a", "hel_k1", "hel_k2", "hel_k3"), "substitute (hel_k1)-(hel_k3)", appendix.ar),
    ("br", ("b", "hel_k1", "hel_k2", "hel_k3"), "substitute (hel_k1)-(hel_k3)", appendix.br),
    ("cr", ("c", "hel_k1", "hel_k2", "hel_k3"), "substitute (hel_k1)-(hel_k3)", appendix.cr),
    ("dr", ("d", "hel_k1", "hel_k2", "hel_k3"), "substitute (hel_k1)-(hel_k3)", appendix.dr),
    ("er", ("e", "hel_k1", "hel_k2", "hel_k3"), "substitute (hel_k1)-(hel_k3)", appendix.er),
    ("fr", ("f", "hel_k1", "hel_k2", "hel_k3"), "substitute (hel_k1)-(hel_k3)", appendix.fr),
    ("f1r", ("er", "fr"), "solve for f1, use C (xi' + tau_F) = M3", appendix.f1r),
    ("f2r", ("dr", "fr"), "solve for f2, use C (xi' + tau_F) = M3", appendix.f2r),
    ("eq_A", ("ar", "f1r", "f2r"), "substitute f1, f2, differentiate, collect on cos xi, sin xi", appendix.eq_A),
    ("eq_B", ("br", "f1r", "f2r"), "substitute f1, f2, differentiate, collect on cos xi, sin xi", appendix.eq_B),
    ("dif1r", ("eq_A", "eq_B"), "sin xi (eq_A) + cos xi (eq_B)", appendix.dif1r),
    ("dif2r", ("eq_A", "eq_B"), "-cos xi (eq_A) + sin xi (eq_B)", appendix.dif2r),
    ("dif3r", ("cr", "f1r", "f2r"), "substitute f1, f2", appendix.dif3r),
    ("dif_1", ("dif1r",), "restate", appendix.restate),
    ("dif_2", ("dif2r",), "restate", appendix.restate),
    ("dif_3", ("dif3r",), "restate", appendix.restate),
    # Planar branch (Sec. III)
    ("p1", ("dif_1",), "set tau_F = 0", planar.p1),
    ("p2", ("dif_2",), "set tau_F = 0", planar.p2),
    ("p3", ("dif_3",), "set tau_F = 0", planar.p3),
    ("ring_curvature", ("p1",), "dsolve, M3 != 0", planar.ring_curvature),
    ("eqBaux", ("p2", "p3", "ring_curvature"), "solve (p2) for f3, substitute in (p3), integrate under d/ds", planar.eqBaux),
    ("eqB", ("eqBaux",), "integrate once", planar.eqB),
    ("ring", ("eqB",), "dsolve", planar.ring),
    ("f3", ("p2",), "solve for f3", planar.f3_planar),
    ("NLeq", ("f3", "p3"), "differentiate (f3), substitute in (p3), multiply by k_F^2", planar.NLeq),
    ("eqB2", ("NLeq", "ring_curvature"), "set k_F = K, normalise", planar.eqB2),
    ("f3per", ("f3", "ring_curvature", "ring"), "substitute", planar.f3per),
    ("solk_F", ("NLeq",), "branch (B k_F)' = 0, dsolve", planar.solk_F),
    ("solk_F_tension", ("f3", "solk_F"), "substitute", planar.solk_F_tension),
    # Helical branch (Sec. IV)
    ("lan2", (), "assume (Lancret's theorem)", helical.lan2),
    ("eq_B1", ("dif_1", "lan2"), "substitute, divide by beta", helical.eq_B1),
    ("f3_2", ("dif_2", "lan2"), "substitute, solve for f3", helical.f3_2),
    ("eq_B2", ("dif_3", "lan2", "f3_2", "eq_B1"), "substitute, differentiate, subtract (eq_B1)", helical.eq_B2),
    ("sol1", ("eq_B2",), "branch: every term holds a derivative of B tau_F", helical.sol1),
    ("aux5", ("eq_B1", "sol1"), "substitute", helical.aux5),
    ("tf_1", ("aux5",), "factor, tau_F' != 0", helical.tf_1),
    ("f3Zero", ("f3_2", "sol1", "tf_1"), "substitute", helical.f3Zero),
    ("kf_1", ("lan2", "tf_1"), "substitute", helical.kf_1),
    ("F_frenet", ("F", "def_xi"), "change of basis", helical.F_frenet),
    ("F2", ("F_frenet", "f1r", "f2r"), "substitute, sin^2 + cos^2 = 1", helical.F2),
    ("F2_on_helix", ("F2", "tf_1", "kf_1", "f3Zero"), "substitute", helical.F2_on_helix),
    ("Blinha", ("dif_1",), "set k_F, tau_F constant", helical.Blinha),
    ("helix_axis_angle", ("lan2", "sf2"), "axial component of (sf2) on a Lancret frame", helical.helix_axis_angle),
    ("X0", ("helix_axis_angle", "lan2", "tf_1"), "1 / curvature of the projection on the plane normal to the axis", helical.X0),
    # The other Lancret branch, (B tau_F)' != 0 (not in the paper)
    ("lancret_separation", ("eq_B1",), "tau_F = u / B, solve for B'/B", lancret.lancret_separation),
    ("lancret_B", ("lancret_separation",), "integrate log B in u (partial fractions)", lancret.lancret_B),
    ("lancret_torsion", ("lancret_B",), "tau_F = u / B", lancret.lancret_torsion),
    ("lancret_B_of_w", ("lancret_B",), "u = M3 - w", lancret.lancret_B_of_w),
    ("lancret_torsion_of_w", ("lancret_torsion",), "u = M3 - w", lancret.lancret_torsion_of_w),
    ("lancret_w_ode", ("eq_B2", "lancret_B_of_w", "lancret_torsion_of_w"), "substitute, numerator, normalise", lancret.lancret_w_ode),
    ("lancret_first_integral", ("lancret_w_ode",), "divide by lambda^2 w^2, integrate (exact)", lancret.lancret_first_integral),
    ("lancret_energy", ("lancret_first_integral",), "multiply by 2 w'/w^2, integrate (exact)", lancret.lancret_energy),
    ("lancret_closed_form", ("lancret_energy",), "D = 0: q = w^2, q'' = 4E, dsolve, fix the constants", lancret.lancret_closed_form),
    ("lancret_admissible", ("lancret_closed_form",), "solve w^2 = M3^2 for s", lancret.lancret_admissible),
    ("lancret_turning_point", ("lancret_energy",), "w' = 0: roots of the quadratic w^2 w'^2", lancret.lancret_turning_point),
    ("lancret_quadrature", ("lancret_energy", "lancret_turning_point"), "separate, integrate from a turning point", lancret.lancret_quadrature),
    ("lancret_force", ("F2", "lancret_B_of_w", "lancret_torsion_of_w", "lan2", "f3_2"), "substitute", lancret.lancret_force),
    ("lancret_force_magnitude", ("lancret_force", "lancret_first_integral", "lancret_energy"),
     "|F|^2, eliminate w'' and w'^2", lancret.lancret_force_magnitude),
    ("lancret_initial_radius", ("helix_axis_angle", "lan2", "lancret_torsion_of_w"),
     "(X0) with tau_F from (lancret_torsion_of_w)", helical.X0),
    ("lancret_untwisted", ("lancret_B",), "M3 = 0", lancret.lancret_untwisted),
    # The inhomogeneous elastica and inverse design (not in the paper)
    ("elastica_nleq", ("NLeq",), "v = B k_F, divide by k_F^2", elastica.elastica_nleq),
    ("elastica_force", ("F2", "f3"), "tau_F = 0, M3 = 0, f3 from (f3)", elastica.elastica_force),
    ("elastica_first_integral", ("elastica_force", "elastica_nleq"), "|F|^2; its derivative is 2 (v''/k_F) (elastica_nleq)",
     elastica.elastica_first_integral),
    ("elastica_angle", ("elastica_force",), "F fixed in the plane, theta' = k_F, normal component", elastica.elastica_angle),
    ("elastica_tension", ("elastica_force", "elastica_angle"), "tangential component, v'' from (elastica_angle)",
     elastica.elastica_tension),
    ("elastica_energy", ("elastica_angle",), "B uniform: multiply by theta', integrate (exact)", elastica.elastica_energy),
    ("inverse_y_equation", ("elastica_nleq",), "y = v'", elastica.inverse_y_equation),
    ("inverse_y_solution", ("inverse_y_equation",), "sin(theta), -cos(theta) solve it; Wronskian k_F", elastica.inverse_y_solution),
    ("inverse_stiffness", ("inverse_y_solution",), "integrate y = v' along the target curve, divide by k_F", elastica.inverse_stiffness),
    ("inverse_force_x", ("inverse_stiffness",), "v''(0) with theta(0) = 0 at the origin", elastica.inverse_force_x),
    ("inverse_force_y", ("inverse_stiffness",), "v'(0) with theta(0) = 0 at the origin", elastica.inverse_force_y),
    ("inverse_helix_free", ("tf_1",), "solve for B", inverse.inverse_helix_free),
    ("inverse_helix_energy", ("lancret_energy", "lancret_torsion_of_w"), "w = q / sqrt(lambda), q = tau_F^(-1/2); times lambda q^2",
     inverse.inverse_helix_energy),
    ("inverse_helix_stiffness", ("lancret_B_of_w", "lancret_torsion_of_w"), "w = q / sqrt(lambda)", inverse.inverse_helix_stiffness),
    # The second variation about an equilibrium (not in the paper)
    ("jac_directors", (), "definition: delta d_i = w x d_i, first order in eps", jacobi.jac_directors),
    ("jac_twist", ("jac_directors", "dis"), "perturb (dis), first order in eps, solve for delta k", jacobi.jac_twist),
    ("jac_strain", ("jac_twist", "jac_directors", "dis"), "perturb k_i = k . d_i, first order", jacobi.jac_strain),
    ("jac_moment", ("kir1_c", "jac_strain", "jac_directors"), "perturb (kir1_c), first order", jacobi.jac_moment),
    ("jac_legendre", ("jac_moment",), "Hessian of the strain energy; equals d(delta M)/d(w')", jacobi.jac_legendre),
    ("jac_force", ("dis", "F"), "perturb (kir1_a), first order", jacobi.jac_force),
    ("jac_moment_balance", ("kir1_c", "F", "dis", "jac_directors"), "perturb (kir1_b) and d3, first order",
     jacobi.jac_moment_balance),
    ("jac_position", ("dis", "jac_directors"), "perturb x' = d3, first order", jacobi.jac_position),
    ("jac_system", ("jac_moment", "jac_force", "jac_moment_balance", "jac_position"),
     "solve for the twelve derivatives, Jacobian in Y", jacobi.jac_system),
    ("jac_frenet", ("jac_system", "def_xi", "hel_k1", "hel_k2", "k3", "F_frenet", "twist_rate"),
     "turn each block by (def_xi), substitute, sin^2 + cos^2 = 1", jacobi.jac_frenet),
    ("jac_straight", ("jac_frenet",), "k_F = 0, drop the two axial unknowns", jacobi.jac_straight),
    ("jac_clamped", ("jac_system",), "definition: w(0) = 0, delta x(0) = 0, unit (delta F(0), delta M(0))", jacobi.jac_clamped),
    # The stability of closed rods: the constrained second variation (not in the paper)
    ("closed_directors", (), "definition: d_i turned by exp(eps w x), second order in eps", closed.closed_directors),
    ("closed_strain", ("closed_directors", "dis", "jac_strain"), "k_i = d_(i+1)' . d_(i+2), second order in eps",
     closed.closed_strain),
    ("closed_lagrangian", ("kir1_c", "closed_strain", "closed_directors", "F"),
     "W = k . M / 2 minus F . d3 (F the multiplier of closure)", closed.closed_lagrangian),
    ("closed_stationarity", ("closed_lagrangian", "kir1_c", "kir1_b"),
     "first order in eps, integrate by parts: minus (kir1_b)", closed.closed_stationarity),
    ("closed_second_variation", ("closed_lagrangian",), "second eps-derivative at eps = 0", closed.closed_second_variation),
    ("closed_frenet", ("closed_second_variation", "def_xi", "hel_k1", "hel_k2", "k3", "F_frenet", "twist_rate"),
     "w = R^T u with R from (def_xi), substitute, sin^2 + cos^2 = 1", closed.closed_frenet),
    ("closed_density_matrix", ("closed_frenet",), "half the Hessian in (u, u')", closed.closed_density_matrix),
    ("closed_constraint", ("closed_directors",), "first order of int d3 ds = 0, on (n, b, t)", closed.closed_constraint),
    ("closed_jacobi_operator", ("closed_density_matrix",), "half the Euler-Lagrange expression of q",
     closed.closed_jacobi_operator),
    ("closed_rigid_modes", ("closed_jacobi_operator", "closed_constraint", "frenet_rotation"),
     "u' = -omega x u; F' = 0 in space and M' = F x t", closed.closed_rigid_modes),
    ("closed_spin_mode", ("closed_jacobi_operator", "closed_constraint", "closed_density_matrix", "frenet_rotation"),
     "u = c t, c constant; F' = 0 in space and M' = F x t", closed.closed_spin_mode),
    ("closed_ring_density", ("closed_density_matrix", "ring_curvature", "ring", "f3per", "F2"),
     "A0 = B0 = 0, tau_F = 0, C constant", closed.closed_ring_density),
    ("closed_ring_modes", ("closed_ring_density",), "u = u_k exp(i k K s): Z^H H Z", closed.closed_ring_modes),
    ("closed_ring_constraint", ("closed_constraint", "ring_curvature"), "integrate mode k on the ring, in space",
     closed.closed_ring_constraint),
    ("closed_ring_thresholds", ("closed_ring_modes",), "det H_k = 0, solve for M3 R / B, smallest positive root",
     closed.closed_ring_thresholds),
    ("closed_michell", ("closed_ring_thresholds",), "increasing in k: the value at k = 2", closed.closed_michell),
    # The general constitutive law: anisotropy, intrinsic curvature and twist (not in the paper); (a)-(c), (ar)-(cr)
    # do not hold the law and are the paper's; every step is the paper's function with the law as an input
    ("law_gen", (), "assume: B1, B2, C, intrinsic kh1, kh2, kh3 unknown functions of s", law.general_rod),
    ("kir1_c_gen", ("dis", "law_gen"), "constitutive law, about the intrinsic strains", statics.kir1_c),
    ("kir1_b_gen", ("kir1_c_gen", "F", "dis"), "M' - F x d3 = 0, derivative in the moving basis", statics.kir1_b),
    ("d_gen", ("kir1_b_gen",), "project on d1", statics.eq_d),
    ("e_gen", ("kir1_b_gen",), "project on d2", statics.eq_e),
    ("f_gen", ("kir1_b_gen",), "project on d3", statics.eq_f),
    ("k3_gen", ("f_gen",), "C (k3 - kh3) = M3(s), solve for k3", statics.k3_law),
    ("torsion_gen", ("f_gen",), "(f) solved for M3(s)': bending couples into twist", statics.torsion_rate),
    ("twist_rate_gen", ("k3_gen", "hel_k3"), "solve (hel_k3) for xi', k3 from (k3_gen)", frenet.twist_rate),
    ("dr_gen", ("d_gen", "hel_k1", "hel_k2", "hel_k3"), "substitute (hel_k1)-(hel_k3)", appendix.dr),
    ("er_gen", ("e_gen", "hel_k1", "hel_k2", "hel_k3"), "substitute (hel_k1)-(hel_k3)", appendix.er),
    ("fr_gen", ("f_gen", "hel_k1", "hel_k2", "hel_k3"), "substitute (hel_k1)-(hel_k3)", appendix.fr),
    ("torsion_rate_gen", ("fr_gen",), "(fr_gen) solved for M3(s)'", statics.torsion_rate),
    ("f1r_gen", ("er_gen", "fr_gen", "law_gen"), "solve for f1, use C (xi' + tau_F - kh3) = M3(s)", appendix.f1r),
    ("f2r_gen", ("dr_gen", "fr_gen", "law_gen"), "solve for f2, use C (xi' + tau_F - kh3) = M3(s)", appendix.f2r),
    ("eq_A_gen", ("ar", "f1r_gen", "f2r_gen", "law_gen", "twist_rate_gen", "torsion_rate_gen"),
     "substitute f1, f2, differentiate, xi' and M3' from their rates, collect on cos xi, sin xi", appendix.eq_A),
    ("eq_B_gen", ("br", "f1r_gen", "f2r_gen", "law_gen", "twist_rate_gen", "torsion_rate_gen"),
     "substitute f1, f2, differentiate, xi' and M3' from their rates, collect on cos xi, sin xi", appendix.eq_B),
    ("dif1r_gen", ("eq_A_gen", "eq_B_gen", "law_gen"), "sin xi (eq_A_gen) + cos xi (eq_B_gen)", appendix.dif1r),
    ("dif2r_gen", ("eq_A_gen", "eq_B_gen", "law_gen"), "-cos xi (eq_A_gen) + sin xi (eq_B_gen)", appendix.dif2r),
    ("dif3r_gen", ("cr", "f1r_gen", "f2r_gen", "law_gen"), "substitute f1, f2", appendix.dif3r),
    ("p1_gen", ("dif1r_gen",), "set tau_F = 0", planar.p1),
    ("Blinha_gen", ("dif1r_gen",), "set k_F, tau_F constant", helical.Blinha),
)

# the general chain's steps and the paper's step each one specializes to (B1 = B2 = B, kh = 0, M3(s) = M3)
SPECIALIZES_TO = {"kir1_c_gen": "kir1_c", "kir1_b_gen": "kir1_b", "d_gen": "d", "e_gen": "e", "f_gen": "f",
                  "k3_gen": "k3", "twist_rate_gen": "twist_rate", "dr_gen": "dr", "er_gen": "er", "fr_gen": "fr",
                  "f1r_gen": "f1r", "f2r_gen": "f2r", "eq_A_gen": "eq_A", "eq_B_gen": "eq_B", "dif1r_gen": "dif1r",
                  "dif2r_gen": "dif2r", "dif3r_gen": "dif3r", "p1_gen": "p1", "Blinha_gen": "Blinha"}


# (first label of a part, its title, whether the paper derives it): how the documents are divided
PARTS = (
    ("F", "Vector statics and the component equations (Sec. II)", True),
    ("def_xi", "The Frenet description", True),
    ("ar", "Appendix A: the elimination of f1 and f2", True),
    ("p1", "Planar solutions (Sec. III)", True),
    ("lan2", "Helical solutions (Sec. IV)", True),
    ("lancret_separation", "Beyond the paper: the Lancret branch with (B tau_F)' != 0", False),
    ("elastica_nleq", "Beyond the paper: the inhomogeneous elastica and inverse design", False),
    ("jac_directors", "Beyond the paper: the second variation (Jacobi equations)", False),
    ("closed_directors", "Beyond the paper: the stability of closed rods", False),
    ("law_gen", "Beyond the paper: the general constitutive law", False),
)


def parts():
    """label -> (title, from the paper) of the part each step belongs to, in chain order."""
    starts = {first: (title, paper) for first, title, paper in PARTS}
    current, owner = None, {}
    for label, *_ in CHAIN:
        current = starts.get(label, current)
        owner[label] = current
    return owner


@dataclass(frozen=True)
class Step:
    label: str
    inputs: tuple
    rule: str
    result: object
    function: str


@cache
def derivation():
    """Run the chain once; label -> Step, in order."""
    results, steps = {}, {}
    for label, inputs, rule, step in CHAIN:
        result = step(*(results[name] for name in inputs))
        results[label] = result
        steps[label] = Step(label, inputs, rule, result, f"{step.__module__}.{step.__name__}")
    return steps


def result(label):
    """The derived SymPy object of one step."""
    return derivation()[label].result


def labels():
    """Every step's label, in chain order, read from CHAIN without running the derivation."""
    return [label for label, *_ in CHAIN]


def lineage(label):
    """The steps that lead to `label`, in chain order, ending with it; KeyError before any derivation
    when no step has that label."""
    inputs = {name: needs for name, needs, *_ in CHAIN}
    if label not in inputs:
        raise KeyError(label)
    needed, todo = set(), [label]
    while todo:
        name = todo.pop()
        if name not in needed:
            needed.add(name)
            todo.extend(inputs[name])
    return [step for name, step in derivation().items() if name in needed]
