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
