"""The constitutive law as an input: the paper's rod is one value of it, the general rod another."""
from sympy import Derivative, S, expand

from derive import appendix, statics
from derive.law import GENERAL_ROD, PAPER_ROD, kh1, kh2, kh3, specialize
from derive.model import B, C, M3, Mt, k1, k2, k3, kF, s, xi
from derive.registry import SPECIALIZES_TO, result


def test_the_paper_rod_is_the_default_law_and_gives_the_printed_constitutive_law():
    twist = result("dis")
    assert statics.kir1_c(twist) == statics.kir1_c(twist, PAPER_ROD) == result("kir1_c")
    assert list(result("kir1_c")) == [B(s) * k1(s), B(s) * k2(s), C(s) * k3(s)]


def test_the_general_moment_vanishes_exactly_at_the_intrinsic_strains():
    assert GENERAL_ROD.moment((kh1(s), kh2(s), kh3(s))) == (0, 0, 0)
    assert GENERAL_ROD.moment((k1(s), k2(s), k3(s)))[1] == expand(GENERAL_ROD.B2 * (k2(s) - kh2(s)))


def test_the_torsional_moment_is_constant_only_where_f_does_not_couple_bending_and_twist():
    assert statics.torsional_moment(result("f")).rhs == M3
    assert statics.torsional_moment(result("f_gen")).rhs == Mt(s)
    coupling = result("torsion_gen").rhs  # k2 M1 - k1 M2
    assert expand(specialize(coupling)) == 0 and expand(coupling) != 0


def test_xi_drops_out_of_the_paper_chain_and_stays_in_the_general_one():
    for label in ("dif1r", "dif2r", "dif3r"):
        assert not result(label).has(xi(s)) and result(f"{label}_gen").has(xi(s))


def test_every_general_step_specializes_to_the_paper_step_of_its_name():
    for general, paper in SPECIALIZES_TO.items():
        difference = [g - p for g, p in zip(_parts(specialize(result(general))), _parts(result(paper)))]
        assert all(expand(d.doit()) == 0 for d in difference), general


def test_a_dropped_intrinsic_term_is_invisible_to_the_specialization_but_not_to_the_general_chain():
    """kh enters only the general chain: a law that forgot kh2 specializes to the paper all the same."""
    forgetful = GENERAL_ROD.__class__(GENERAL_ROD.B1, GENERAL_ROD.B2, C(s), kh1(s), S.Zero, kh3(s))
    moment = statics.kir1_c(result("dis"), forgetful)
    assert [specialize(m) for m in moment] == [specialize(m) for m in result("kir1_c_gen")]
    assert moment != result("kir1_c_gen")


def test_the_general_forces_keep_the_bending_moments_whole():
    assert result("f1r_gen").rhs.has(Derivative(GENERAL_ROD.B2 * kF(s), s))
    assert result("f2r_gen").rhs.has(Derivative(GENERAL_ROD.B1 * kF(s), s))
    assert appendix.units(PAPER_ROD) == appendix.UNITS and appendix.units(GENERAL_ROD) == GENERAL_ROD.bending_moments()


def _parts(obj):
    if hasattr(obj, "lhs"):
        return [obj.lhs, obj.rhs]
    return list(obj) if hasattr(obj, "shape") else [obj]
