"""The equation audit: every label of the paper, and altered prints are never called a match."""
from dataclasses import replace

import pytest
from sympy import Add, Integer

from checks.equations import audit, audit_entry
from derive.printed import BY_LABEL, EQUATION, PRINTED
from derive.registry import derivation
from tests.paper import paper_labels


@pytest.fixture(scope="module")
def verdicts():
    return {v.label: v for v in audit()}


def test_every_label_of_the_paper_has_a_verdict(verdicts):
    labels = paper_labels()
    assert len(labels) == len(set(labels))
    assert set(labels) == set(verdicts)
    for v in verdicts.values():
        assert v.status in {"match", "misprint", "undecided", "not-checkable", "alias"} and v.method


def test_the_misprints_are_dif3r_and_sf3_and_nothing_else_fails(verdicts):
    statuses = {label: v.status for label, v in verdicts.items()}
    assert {label for label, status in statuses.items() if status == "misprint"} == {"dif3r", "sf3"}
    assert "undecided" not in statuses.values()
    assert all(statuses[p.label] == "match" for p in PRINTED if p.kind == EQUATION and p.label not in {"dif3r", "sf3"})


def test_dif3r_is_reported_with_the_missing_factor_and_the_corrected_form(verdicts):
    detail = verdicts["dif3r"].detail
    assert "factor $k_{F}$ is missing" in detail and "corrected: $k_{F} \\left(B k_{F}\\right)' + f_{3}'$" in detail


def test_sf3_is_reported_as_an_undefined_symbol(verdicts):
    assert "undefined symbol tau_f (the derivation has tau_F)" in verdicts["sf3"].detail


def test_aliases_point_to_their_twin(verdicts):
    assert verdicts["es1_r"].method == "alias of ar" and verdicts["fs"].method == "alias of f1r"


def _flip_first_term(expr):
    terms = Add.make_args(expr)
    return -terms[0] + Add(*terms[1:])


ALTERED = ["a", "d", "dif_1", "dif_2", "eq_A", "eq_B2", "NLeq", "eq_B1", "p3"]


@pytest.mark.parametrize("label", ALTERED)
def test_a_flipped_sign_is_a_misprint(label):
    entry = BY_LABEL[label]
    altered = replace(entry, printed=_flip_first_term(entry.printed))
    verdict = audit_entry(altered, derivation())
    assert verdict.status == "misprint", verdict


@pytest.mark.parametrize("label", ["f3", "tf_1", "kf_1", "ring", "X0", "f1r", "k3"])
def test_a_dropped_factor_is_a_misprint(label):
    entry = BY_LABEL[label]
    lhs, rhs = entry.printed.lhs, entry.printed.rhs
    factors = rhs.as_ordered_factors() if rhs.is_Mul else Add.make_args(rhs)
    dropped = rhs / factors[-1] if rhs.is_Mul else rhs - factors[-1]
    altered = replace(entry, printed=entry.printed.func(lhs, dropped))
    assert audit_entry(altered, derivation()).status == "misprint"


def test_a_wrong_stated_factor_is_a_misprint():
    altered = replace(BY_LABEL["Blinha"], factor=Integer(1))
    verdict = audit_entry(altered, derivation())
    assert verdict.status == "misprint" and "wrong sign" in verdict.detail
