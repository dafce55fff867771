"""The equation audit: every printed label against the derived step of the same label."""
import difflib
from dataclasses import dataclass

from sympy import Add, Eq, Matrix, MatrixBase, cancel, expand, srepr
from sympy.core.function import AppliedUndef

from derive.latex import latex
from derive.model import MODEL_FUNCTIONS, MODEL_SYMBOLS
from derive.printed import ALIAS, NOT_CHECKABLE, PRINTED
from derive.registry import derivation

from .zero import _symbolic_layers, all_zero, components

MATCH, MISPRINT, UNDECIDED = "match", "misprint", "undecided"


@dataclass(frozen=True)
class EquationVerdict:
    label: str
    status: str
    method: str
    printed: object
    derived: object
    detail: str

    def as_json(self):
        return {
            "label": self.label,
            "status": self.status,
            "method": self.method,
            "printed": _as_json(self.printed),
            "derived": _as_json(self.derived),
            "detail": self.detail,
        }


def _as_json(obj):
    if obj is None:
        return None
    return {"latex": latex(obj), "srepr": srepr(obj)}


def _names(expr):
    functions = {f.func for f in expr.atoms(AppliedUndef)}
    return functions, expr.free_symbols


def undefined_names(printed, derived):
    """Functions and symbols of the printed form that neither the model nor the derivation know."""
    functions, symbols = _names(Matrix(components(printed)))
    known_functions, known_symbols = _names(Matrix(components(derived)))
    unknown = sorted(
        {f.__name__ for f in functions - known_functions - MODEL_FUNCTIONS}
        | {str(x) for x in symbols - known_symbols - MODEL_SYMBOLS}
    )
    vocabulary = sorted({f.__name__ for f in MODEL_FUNCTIONS} | {str(x) for x in MODEL_SYMBOLS})
    notes = []
    for name in unknown:
        near = difflib.get_close_matches(name, vocabulary, n=1)
        notes.append(f"undefined symbol {name}" + (f" (the derivation has {near[0]})" if near else ""))
    return notes


def _same(first, second):
    return _symbolic_layers(first - second) is not None


def describe_terms(printed, derived):
    """What differs term by term between a printed and a derived expression (both read as = 0)."""
    printed_terms, derived_terms = list(Add.make_args(printed)), list(Add.make_args(derived))
    for term in list(printed_terms):
        twin = next((other for other in derived_terms if _same(term, other)), None)
        if twin is not None:
            printed_terms.remove(term)
            derived_terms.remove(twin)
    notes = []
    if len(printed_terms) == len(derived_terms):
        for term, twin in zip(printed_terms, derived_terms):
            ratio = cancel(expand(term.doit()) / expand(twin.doit()))
            if ratio == -1:
                notes.append(f"wrong sign: the term ${latex(twin)}$ is printed as ${latex(term)}$")
            elif ratio.atoms(AppliedUndef) - {f for f in ratio.atoms(AppliedUndef) if f.func in MODEL_FUNCTIONS}:
                notes.append(f"the term ${latex(twin)}$ is printed as ${latex(term)}$")
            elif ratio.is_number:
                notes.append(f"wrong factor {ratio}: the term ${latex(twin)}$ is printed as ${latex(term)}$")
            else:
                notes.append(f"the term ${latex(twin)}$ is printed as ${latex(term)}$ (a factor ${latex(1 / ratio)}$ is missing)")
        return notes
    missing = ", ".join(f"${latex(t)}$" for t in derived_terms) or "none"
    extra = ", ".join(f"${latex(t)}$" for t in printed_terms) or "none"
    return [f"terms missing from the print: {missing}; terms the derivation does not have: {extra}"]


def describe_difference(printed, derived):
    notes = undefined_names(printed, derived)
    pairs = list(zip(components(printed), components(derived)))
    for index, (p, q) in enumerate(pairs):
        if _same(p, q) or all_zero([p - q]).zero is True:
            continue
        prefix = f"component {index + 1}: " if len(pairs) > 1 else ""
        notes.extend(prefix + note for note in describe_terms(p, q))
    return "; ".join(notes)


def scaled(derived, factor):
    """factor x derived, keeping the printed shape (Eq, vector or expression)."""
    if factor == 1:
        return derived
    if isinstance(derived, MatrixBase):
        return derived * factor
    if isinstance(derived, Eq):
        return Eq(derived.lhs, derived.lhs + factor * (derived.rhs - derived.lhs))
    return factor * derived


def audit_entry(entry, steps):
    if entry.kind == ALIAS:
        return EquationVerdict(entry.label, "alias", f"alias of {entry.twin}", None, None, entry.note)
    if entry.kind == NOT_CHECKABLE:
        derived = steps[entry.label].result if entry.label in steps else None
        return EquationVerdict(entry.label, NOT_CHECKABLE, "none", entry.printed, derived, entry.note)
    derived = steps[entry.label].result
    target = scaled(derived, entry.factor)
    differences = [p - entry.factor * q for p, q in zip(components(entry.printed), components(derived))]
    verdict = all_zero(differences)
    relation = f"printed = {entry.factor} x derived; " if entry.factor != 1 else ""
    note = f"{relation}{entry.note}".strip("; ")
    if verdict.zero is True:
        return EquationVerdict(entry.label, MATCH, verdict.method, entry.printed, derived, note)
    if verdict.zero is None:
        return EquationVerdict(entry.label, UNDECIDED, verdict.method, entry.printed, derived,
                               f"largest residual {verdict.residual:.3g}; {note}".strip("; "))
    wrong = describe_difference(entry.printed, target)
    corrected = f"corrected: ${latex(target)}$"
    return EquationVerdict(entry.label, MISPRINT, verdict.method, entry.printed, derived,
                           "; ".join(x for x in (wrong, corrected, note) if x))


def audit(entries=PRINTED):
    """Verdicts for every printed entry, in the paper's order."""
    steps = derivation()
    return [audit_entry(entry, steps) for entry in entries]
