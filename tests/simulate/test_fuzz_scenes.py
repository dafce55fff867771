"""Fuzzing `rods scene`: any file ends in exit 0-2 with strict JSON, or exit 3 with a message; never a traceback.

Scene files are drawn from a grammar: the real tables and keys mixed with wrong ones, values of
every TOML type, stiffness expressions that include hostile ones (deep nesting, huge constants,
poles, kinks, unknown names, attribute access), and plain random bytes.
"""
import contextlib
import io
import json
import time

from hypothesis import given, settings
from hypothesis import strategies as st

from rods.cli import main

SECONDS = 60  # bound on one run, whatever the file

atoms = st.sampled_from(["s", "1", "0", "0.5", "1e-300", "1e300", "eps", "-2", "s*s", "x", "__import__", "s.real"])
functions = st.sampled_from(["sin", "cos", "tan", "exp", "log", "sqrt", "sinh", "cosh", "tanh", "abs", "open", "eval"])
operators = st.sampled_from(["+", "-", "*", "/", "**"])

expressions = st.recursive(
    atoms,
    lambda inner: st.one_of(
        st.tuples(inner, operators, inner).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(functions, inner).map(lambda t: f"{t[0]}({t[1]})"),
    ),
    max_leaves=12,
)
hostile = st.sampled_from([
    "1 + " + "(" * 80 + "s" + ")" * 80, "+".join(["s"] * 700), "((10**64)**64)**64", "exp(exp(exp(exp(s))))",
    "1/(s - 1)", "1 + 0.1*abs(s - 2)", "1 - s", "1 + 0.999999*sin(s)", "(s - 1)**2", "1 + tan(s)", "lambda: 0",
    "[1, 2]", "1 if s else 2", "s[0]", "1 +", "", "\x00", "1e400", "sqrt(-1)", "log(0) + 2",
])
stiffness = st.one_of(expressions.map(lambda e: f"1 + 0.1*{e}"), expressions, hostile, st.integers(-3, 3), st.floats(allow_nan=True))


def toml_value():
    scalars = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True), st.booleans(),
                        st.text(max_size=8), stiffness.map(str))
    return st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                        st.dictionaries(st.sampled_from(["tangent", "normal", "a"]), inner, max_size=2)),
                        max_leaves=4)


def _render(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if value != value else ("inf" if value > 0 else "-inf") if value in (float("inf"), float("-inf")) else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string is a JSON string
    if isinstance(value, list):
        return "[" + ", ".join(_render(v) for v in value) + "]"
    return "{" + ", ".join(f"{k} = {_render(v)}" for k, v in value.items()) + "}"


FAMILY_KEYS = {"planar": {"initial_curvature": st.floats(0.01, 2), "moment_constant": st.floats(-1, 1), "closed": st.booleans()},
               "generalized-helix": {"initial_curvature": st.floats(0.01, 1), "lancret_ratio": st.floats(-10, 10)},
               "ring": {"curvature": st.floats(0.05, 2), "a0": st.floats(-1, 1), "b0": st.floats(-1, 1), "c0": st.floats(-2, 4)},
               "circular-helix": {"curvature": st.floats(-1, 1), "torsion": st.floats(-1, 1)},
               "straight": {},
               "lancret": {"lambda": st.floats(0.1, 1e6), "energy": st.floats(-1, 1), "D": st.floats(-1, 1),
                           "s0": st.floats(-50, 50), "lancret_ratio": st.floats(-5, 5),
                           "branch": st.sampled_from(["inner", "outer", "middle"])}}
WANTS = ["curvature", "torsion", "centerline", "frenet-frame", "material-frame", "twist-density", "force", "moment",
         "residual", "centreline"]


@st.composite
def scene_files(draw):
    family = draw(st.sampled_from(list(FAMILY_KEYS) + ["helix"]))
    rod = {"length": draw(st.one_of(st.floats(0.5, 150), st.sampled_from([0, -1, 1e9, 1e300]), toml_value())),
           "bending": draw(stiffness), "torsional_moment": draw(st.one_of(st.floats(-0.2, 0.2), st.just(0)))}
    if draw(st.booleans()):
        rod["twisting"] = draw(stiffness)
    solution = {"family": draw(st.one_of(st.just(family), toml_value()))}
    for key, values in FAMILY_KEYS.get(family, {}).items():
        if draw(st.booleans()):
            solution[key] = draw(st.one_of(values, toml_value()))
    output = {"want": draw(st.one_of(st.lists(st.sampled_from(WANTS), min_size=1, max_size=4), toml_value())),
              "samples": draw(st.one_of(st.integers(2, 2000), toml_value())),
              "tolerance": draw(st.one_of(st.sampled_from([1e-6, 1e-10, 1e-16]), toml_value()))}
    tables = {"rod": rod, "solution": solution, "output": output, "parameters": {"eps": draw(st.floats(-1, 1))}}
    for name in draw(st.lists(st.sampled_from(list(tables)), max_size=2)):
        tables.pop(name, None)  # a missing table
    if draw(st.booleans()):
        table = draw(st.sampled_from(list(tables) or ["rod"]))
        tables.setdefault(table, {})[draw(st.sampled_from(["lenght", "want", "x", "family"]))] = draw(toml_value())
    lines = []
    for name, entries in tables.items():
        lines.append(f"[{name}]")
        lines += [f"{key} = {_render(value)}" for key, value in entries.items()]
    return "\n".join(lines).encode("utf-8")


files = st.one_of(scene_files(), st.binary(max_size=200))


@settings(max_examples=3 * settings.default.max_examples)  # 36 in the ci profile
@given(files)
def test_any_scene_file_ends_in_json_or_a_message(tmp_path_factory, content):
    folder = tmp_path_factory.mktemp("fuzz")
    path = folder / "fuzzed.toml"
    path.write_bytes(content)
    started = time.perf_counter()
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["scene", str(path), "--out", str(folder / "out")])
    elapsed, err = time.perf_counter() - started, err.getvalue()
    assert elapsed < SECONDS, f"{elapsed:.1f} s"
    assert "Traceback" not in err
    if code == 3:
        assert err.startswith("rods scene: scene fuzzed.toml") and len(err.strip()) > 30
        return
    assert code in (0, 1, 2), (out.getvalue(), err)
    summary = (folder / "out" / "fuzzed" / "summary.json").read_text()

    def refuse(constant):
        raise AssertionError(f"{constant} in summary.json")
    json.loads(summary, parse_constant=refuse)
