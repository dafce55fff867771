"""The stiffness parser: allowed expressions come back as SymPy, everything else is a SceneError."""
import ast

import pytest
from hypothesis import given, settings, strategies as st
from sympy import Expr, Rational, sin

from simulate.scene.errors import SceneError
from simulate.scene.expressions import FUNCTIONS, S, parse

WHERE = "scene test.toml: [rod] bending"


def test_allowed_expression_becomes_exact_sympy():
    expr = parse("1 + 0.1*sin(0.04*s + 2)", {}, WHERE)
    assert expr == 1 + sin(Rational(1, 25) * S + 2) / 10


def test_parameters_are_substituted():
    assert parse("a*s", {"a": Rational(3)}, WHERE) == 3 * S


@pytest.mark.parametrize("text, fragment", [
    ("__import__('os').system('echo hi')", "not allowed"),
    ("s.real", "Attribute is not allowed"),
    ("open('x')", "not allowed"),
    ("x + 1", "unknown name 'x'"),
    ("(lambda: 1)()", "not allowed"),
    ("[s][0]", "not allowed"),
    ("2**1000", "exponent"),
    ("s**s", "exponent"),
    ("2**log(-1)", "exponent log(-1) is not a number"),
    ("1/0", "division by zero"),
    ("1 +", "is not an expression"),
    ("sin(s, 2)", "exactly one argument"),
    ("s if s else 1", "not allowed"),
])
def test_disallowed_input_raises_a_scene_error_naming_the_place(text, fragment):
    with pytest.raises(SceneError) as caught:
        parse(text, {}, WHERE)
    assert fragment in str(caught.value) and str(caught.value).startswith(WHERE)


def test_the_text_is_never_executed(tmp_path):
    marker = tmp_path / "ran"
    with pytest.raises(SceneError):
        parse(f"__import__('pathlib').Path({str(marker)!r}).touch()", {}, WHERE)
    assert not marker.exists()


def _outcome_is_safe(text):
    try:
        result = parse(text, {"a": Rational(2)}, WHERE)
    except SceneError:
        return
    assert isinstance(result, Expr) and result.free_symbols <= {S}


@settings(max_examples=300)
@given(st.text(alphabet="s a+-*/()0123456789.,_ eixnpqrtlobgcwd'[]:=<>!", max_size=40))
def test_random_strings_parse_or_raise_the_scene_error(text):
    _outcome_is_safe(text)


NAMES = st.sampled_from(["s", "a", "x", "os", "__import__", "eval"] + list(FUNCTIONS))
LEAVES = st.one_of(st.builds(ast.Name, NAMES, st.just(ast.Load())),
                   st.builds(ast.Constant, st.one_of(st.integers(-5, 5), st.floats(-10, 10, allow_nan=False), st.text(max_size=3), st.none())))


def _extend(children):
    operators = st.sampled_from([ast.Add(), ast.Sub(), ast.Mult(), ast.Div(), ast.Pow(), ast.Mod(), ast.BitXor(), ast.FloorDiv()])
    return st.one_of(
        st.builds(ast.BinOp, children, operators, children),
        st.builds(ast.UnaryOp, st.sampled_from([ast.USub(), ast.UAdd(), ast.Not(), ast.Invert()]), children),
        st.builds(lambda f, a: ast.Call(ast.Name(f, ast.Load()), [a], []), NAMES, children),
        st.builds(lambda v, name: ast.Attribute(v, name, ast.Load()), children, st.sampled_from(["real", "__class__"])),
        st.builds(lambda v, i: ast.Subscript(v, i, ast.Load()), children, children),
    )


@settings(max_examples=300)
@given(st.recursive(LEAVES, _extend, max_leaves=12))
def test_random_syntax_trees_parse_or_raise_the_scene_error(tree):
    text = ast.unparse(ast.fix_missing_locations(ast.Expression(tree)))
    _outcome_is_safe(text)


def _planar(bending, length, want=("curvature",)):
    import rods

    return rods.loads(f'[parameters]\nzero = 0\n[rod]\nlength = {length}\nbending = "{bending}"\n[solution]\n'
                      f'family = "planar"\ninitial_curvature = 0.2\n[output]\nwant = {list(want)!r}\nsamples = 101'
                      .replace("'", '"'), "zero.toml")


# (bending, length, where the first undefined point is): a term undefined somewhere on [0, L] times zero
UNDEFINED_TIMES_ZERO = [
    ("1.4 + 0*log(s - 100)", 50, 0.0),
    ("1.4 + 0*log(s - 100)", 130, 0.0),
    ("1 + 0*log(100 - s)", 130, 100.0),
    ("1 + 0*sqrt(s - 200)", 130, 0.0),
    ("1 + 0/(s - s)", 130, 0.0),
    ("1 + 0*(s - s)**(-1)", 130, 0.0),
    ("1 + log(s - 100)**0", 50, 0.0),
    ("1 + 0*log(-1)", 50, 0.0),
    ("1 + zero*log(s - 100)", 50, 0.0),
    ("1 + 0*s*log(s - 100)", 50, 0.0),
    ("(1 + 0*sqrt(s - 200))**2", 50, 0.0),
    ("2 + 0*(s - 10)**(-1)", 50, 10.0),
]


@pytest.mark.parametrize("bending, length, first", UNDEFINED_TIMES_ZERO, ids=[f"{b} on {n}" for b, n, _ in UNDEFINED_TIMES_ZERO])
def test_a_term_undefined_on_the_rod_is_refused_even_multiplied_by_zero(bending, length, first):
    import re

    import rods

    with pytest.raises(rods.SceneError) as refused:
        rods.compute(_planar(bending, length))
    message = str(refused.value)
    assert message.startswith(f"scene zero.toml: [rod] bending: '{bending}': B "), message
    point = float(re.search(r"(?:first at|near) s = ([-\d.e+]+)", message).group(1))
    assert abs(point - first) <= 1e-6 * length and "undefined" in message


def test_a_zero_times_a_term_defined_on_the_rod_is_zero_and_so_are_its_derivatives():
    import numpy

    import rods
    from simulate.scene import formula

    assert formula.parse("0*s + 0*sin(s)*exp(s) + 0*s**3", {}, WHERE) == formula.ZERO  # defined everywhere: dropped
    assert formula.parse("0*log(s - 100)", {}, WHERE) != formula.ZERO  # kept until [0, L] is proved
    want = ("curvature", "force", "residual")  # B, B' and B''
    plain = rods.compute(_planar("1.4", 130, want))
    for bending in ("1.4 + 0*log(s + 1)", "1.4 + 0*sqrt(s)", "1.4 + 0*(s + 1)**(-2)", "1.4 + (s + 1)**0.5*0"):
        zero = rods.compute(_planar(bending, 130, want))
        for name in want:
            assert numpy.array_equal(zero[name], plain[name]), (bending, name)
