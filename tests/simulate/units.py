"""A change of units of a scene, and the dimension of everything a run reports.

Lengths are multiplied by `length`, forces by `force`; a moment is then force x length, a stiffness
(B, C) force x length^2, a curvature 1 / length. `change_units` rewrites a scene document (the
dict TOML gives) into the new units: numbers by their dimension, expressions of s by
f(s) -> scale * f(s / length).
"""
import math
import re
import tomllib

DEFAULT_TOLERANCE = 1e-10  # [output] tolerance when a scene gives none (simulate.scene.schema)
from tests.simulate.scenes import SHIPPED, _toml_value

# dimension of each number as (power of length, power of force)
ROD = {"length": (1, 0), "torsional_moment": (1, 1)}
STIFFNESS = (2, 1)
SOLUTION = {"curvature": (-1, 0), "torsion": (-1, 0), "a0": (2, 1), "b0": (2, 1), "c0": (0, 1),
            "initial_curvature": (-1, 0), "initial_curvature_d1": (-2, 0), "initial_curvature_d2": (-3, 0),
            "moment_constant": (1, 1), "lancret_ratio": (0, 0), "lambda": (-1, -2), "energy": (0, 2), "D": (1, 3),
            "s0": (1, 0), "force": (0, 1), "uniform_value": (2, 1), "B0": (2, 1), "B0_d1": (1, 1), "B0_d2": (0, 1),
            "initial_position": (1, 0)}
EXPRESSIONS = {"target_curvature": (-1, 0), "target_torsion": (-1, 0)}
OUTPUT = {"tolerance": (1, 0)}

# the columns of every table, and the summary's numbers
COLUMNS = {"curvature": [(-1, 0)], "torsion": [(-1, 0)], "centerline": [(1, 0)] * 3, "frenet-frame": [(0, 0)] * 9,
           "material-frame": [(0, 0)] * 9, "twist-density": [(-1, 0)] * 2, "force": [(0, 1)] * 3,
           "moment": [(1, 1)] * 3, "residual": [(-1, 1)] * 3, "stiffness": [(2, 1), (-1, 0)]}
SUMMARY = {"length": (1, 0), "tolerance": (1, 0), "initial_radius": (1, 0), "axis_angle": (0, 0),
           "equilibrium_residual_max": (-1, 1), "equilibrium_residual_at": (1, 0), "equilibrium_rounding_bound": (-1, 1),
           "force_max": (0, 1), "force_magnitude_spread": (0, 1), "residual_max": (-1, 1), "closure_gap": (1, 0),
           "total_turning": (0, 0)}
CONSTANTS = {"lancret_ratio": (0, 0), "torsional_moment": (1, 1), "moment_constant": (1, 1), "ring_curvature": (-1, 0),
             "ring_a0": (2, 1), "ring_b0": (2, 1), "ring_c0": (0, 1), "helix_curvature": (-1, 0), "helix_torsion": (-1, 0),
             "force_x": (0, 1), "force_y": (0, 1), "moment_at_0": (1, 1), "force_magnitude": (0, 1),
             "stiffness_min": (2, 1), "stiffness_max": (2, 1), "energy": (0, 2), "lambda": (-1, -2), "D": (1, 3),
             "s0": (1, 0), "branch_sign": (0, 0), "moment_balance_residual": (1, 1)}
ERRORS = {"centerline": (1, 0), "frenet-frame": (0, 0), "twist-angle": (0, 0), "curvature": (-1, 0),
          "torsion": (-1, 0), "twist-density": (-1, 0)}


def factor(dimension, length, force):
    return length ** dimension[0] * force ** dimension[1]


def _scaled_expression(text, scale, length):
    """scale * f(s / length) as scene text."""
    inner = re.sub(r"\bs\b", f"(s/{length!r})", text)
    return f"({scale!r})*({inner})"


def _scaled_number(value, scale):
    return [_scaled_number(v, scale) for v in value] if isinstance(value, list) else value * scale


def change_units(document, length, force):
    """The scene document in units where lengths are `length` times and forces `force` times larger."""
    out = {table: dict(entries) for table, entries in document.items()}
    rod, solution, output = out["rod"], out["solution"], out.get("output", {})
    for key, dimension in ROD.items():
        if key in rod:
            rod[key] = rod[key] * factor(dimension, length, force)
    for key in ("bending", "twisting"):
        if key in rod:
            rod[key] = _scaled_expression(rod[key], factor(STIFFNESS, length, force), length)
    if solution.get("member") == "uniform" and "uniform_value" not in solution:
        solution["uniform_value"] = 1.0  # the default, a stiffness in the scene's units
    for key, dimension in SOLUTION.items():
        if key in solution:
            solution[key] = _scaled_number(solution[key], factor(dimension, length, force))
    for key, dimension in EXPRESSIONS.items():
        if key in solution:
            solution[key] = _scaled_expression(solution[key], factor(dimension, length, force), length)
    for key, dimension in OUTPUT.items():
        if key in output:
            output[key] = output[key] * factor(dimension, length, force)
    if "tolerance" not in output:
        output["tolerance"] = DEFAULT_TOLERANCE * length  # the default tolerance is a length too
    out["output"] = output
    return out


def shipped(name):
    return tomllib.loads((SHIPPED / f"{name}.toml").read_text())


def as_text(document):
    lines = []
    for table, entries in document.items():
        lines.append(f"[{table}]")
        lines += [f"{key} = {_toml_value(value)}" for key, value in entries.items()]
    return "\n".join(lines) + "\n"


def mirrored(document):
    """The mirror image: M3 -> -M3 (and the twist with it); a planar or straight scene is its own."""
    out = {table: dict(entries) for table, entries in document.items()}
    if "torsional_moment" in out["rod"]:
        out["rod"]["torsional_moment"] = -out["rod"]["torsional_moment"]
    if "torsion" in out["solution"]:
        out["solution"]["torsion"] = -out["solution"]["torsion"]
    return out


def finite(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
