"""The constitutive law as an input: M = B1 (k1 - kh1) d1 + B2 (k2 - kh2) d2 + C (k3 - kh3) d3 (kir1_c_gen).

A law is a small frozen value (stiffnesses and intrinsic strains as expressions in s) that the steps
of the chain take; the paper's rod (kir1_c) is the value PAPER_ROD (B1 = B2 = B, kh = 0), and the
general rod GENERAL_ROD has six unknown functions.  `specialize` maps a result of the general chain
onto the paper's rod, where (f) integrates to the constant M3.
"""
from dataclasses import dataclass

from sympy import Derivative, Function, S

from .model import B, C, M3, Mt, kF, s


@dataclass(frozen=True)
class ConstitutiveLaw:
    """Bending stiffnesses B1, B2 about d1, d2, twisting stiffness C, intrinsic curvature kh1, kh2 and twist kh3."""
    B1: object
    B2: object
    C: object
    kh1: object = S.Zero
    kh2: object = S.Zero
    kh3: object = S.Zero

    def moment(self, twist):
        """The components of M on d1, d2, d3 for the twist vector `twist` (kir1_c_gen)."""
        return (self.B1 * twist[0] - self.B1 * self.kh1, self.B2 * twist[1] - self.B2 * self.kh2,
                self.C * twist[2] - self.C * self.kh3)

    def isotropic_straight(self):
        """B1 = B2 and kh1 = kh2 = 0: the bending moment is B k, (f) integrates to C (k3 - kh3) = M3."""
        return self.B1 == self.B2 and self.kh1 == 0 and self.kh2 == 0

    def _latex(self, printer):
        """M = B1 (k1 - kh1) d1 + ... as the printer writes it (rods derive --explain, derivation.tex)."""
        from .model import k1, k2, k3
        components = (self.B1 * (k1(s) - self.kh1), self.B2 * (k2(s) - self.kh2), self.C * (k3(s) - self.kh3))
        terms = [rf"\left({printer._print(m)}\right) \mathbf{{d}}_{i}" for i, m in enumerate(components, 1)]
        return r"\mathbf{M} = " + " + ".join(terms)

    def bending_moments(self):
        """B1 k_F and B2 k_F (one unit where B1 = B2), kept whole through the elimination (f1r), (f2r)."""
        return tuple(dict.fromkeys((self.B1 * kF(s), self.B2 * kF(s))))


PAPER_ROD = ConstitutiveLaw(B(s), B(s), C(s))

B1, B2 = Function("B_1", real=True), Function("B_2", real=True)
kh1, kh2, kh3 = (Function(rf"\hat{{k}}_{i}", real=True) for i in (1, 2, 3))
GENERAL_ROD = ConstitutiveLaw(B1(s), B2(s), C(s), kh1(s), kh2(s), kh3(s))
LAW_FUNCTIONS = frozenset({B1, B2, kh1, kh2, kh3, Mt})


def general_rod():
    """The general law, every stiffness and intrinsic strain an unknown function of s (kir1_c_gen, assumed)."""
    return GENERAL_ROD


def specialization(law=PAPER_ROD):
    """GENERAL_ROD's functions -> `law`'s expressions, and M3(s) -> M3 where `law` makes (f) exact."""
    values = {B1(s): law.B1, B2(s): law.B2, C(s): law.C, kh1(s): law.kh1, kh2(s): law.kh2, kh3(s): law.kh3}
    if law.isotropic_straight():
        values[Mt(s)] = M3
    return values


def specialize(expr, law=PAPER_ROD):
    """A general result on `law`: its functions replaced, the derivatives of what became zero dropped."""
    replaced = expr.xreplace(specialization(law))  # simultaneous, and inside unevaluated derivatives
    return replaced.replace(lambda e: isinstance(e, Derivative) and not e.expr.has(s), lambda e: S.Zero)
