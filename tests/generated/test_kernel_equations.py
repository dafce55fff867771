"""Each generated kernel against an oracle that does not come from the kernel list.

Derivative kernels (`*_d1`, `*_d2`) are checked by central differences of the kernel below them
along concrete smooth profiles; every other kernel by the equation it solves, written here from the
paper's printed statements (tf_1, kf_1, lan2, X0, k3, hel_k3, solk_F, eqB, f3per, f3, f3_2, F2,
dif_1-dif_3, Blinha). A wrong expression in derive/ that is regenerated into generated/ fails here.
"""
import inspect
import math
import random

import numpy
import pytest

from generated import numpy_kernels

NAMES = sorted(name for name, f in vars(numpy_kernels).items() if inspect.isfunction(f) and not name.startswith("_"))
CONSTANTS = {"torsional_moment": 0.07, "lancret_ratio": 3.3, "moment_constant": 0.4, "ring_curvature": 0.6,
             "ring_a0": 0.2, "ring_b0": -0.15, "ring_c0": 0.5, "helix_curvature": 0.3, "helix_torsion": 0.11,
             "lancret_lambda": 100.0, "lancret_energy": 5.0, "lancret_D": 0.3, "lancret_s0": -3.0, "branch_sign": 1.0}
FIXED = {"lancret_lambda", "lancret_energy", "lancret_D", "lancret_s0", "branch_sign"}  # not rescaled by _draw
PROFILES = {"bending": (1.3, 0.2, 0.7, 0.3), "twisting": (1.1, 0.3, 0.4, 1.0), "curvature": (0.5, 0.1, 0.9, -0.4),
            "torsion": (0.2, 0.05, 1.3, 0.8), "tension": (0.3, 0.2, 0.5, 0.1), "lancret_w": (0.04, 0.01, 0.6, 0.2)}


def _profile(name, order, s):
    """a + b sin(w s + p) and its derivatives."""
    a, b, w, p = PROFILES[name]
    return (a if order == 0 else 0.0) + b * w ** order * math.sin(w * s + p + order * math.pi / 2)


def _argument(name, s):
    if name == "s":
        return s
    if name in CONSTANTS:
        return CONSTANTS[name]
    if name.endswith("_at_0"):
        return _profile(name[:-5], 0, 0.0)
    base, _, order = name.partition("_d")
    return _profile(base, int(order or 0), s)


def _call(name, s, **override):
    kernel = getattr(numpy_kernels, name)
    arguments = {a: override.get(a, _argument(a, s)) for a in inspect.signature(kernel).parameters}
    return float(kernel(**arguments))


def _base(name):
    order = int(name[-1])
    return name[:-3] + ("" if order == 1 else f"_d{order - 1}")


DERIVATIVES = [n for n in NAMES if n[-3:-1] == "_d" and n[-1].isdigit()]


@pytest.mark.parametrize("name", DERIVATIVES)
def test_a_derivative_kernel_is_the_derivative_of_the_kernel_below_it(name):
    base, h = _base(name), 1e-4
    assert PROFILES["torsion"][0] > PROFILES["torsion"][1]  # tau_F stays positive for the tau_F^(-1/2) kernels
    for s in (0.3, 2.1, 5.7):
        difference = (_call(base, s + h) - _call(base, s - h)) / (2 * h)
        assert abs(_call(name, s) - difference) <= 1e-6 * max(1.0, abs(difference)), (name, s)


def _value(name, **values):
    kernel = getattr(numpy_kernels, name)
    return float(kernel(**{a: values[a] for a in inspect.signature(kernel).parameters}))


def _draw(rng):
    return {"bending": rng.uniform(0.3, 3), "bending_d1": rng.uniform(-1, 1), "bending_d2": rng.uniform(-1, 1),
            "bending_d3": rng.uniform(-1, 1), "twisting": rng.uniform(0.3, 3), "curvature": rng.uniform(0.1, 2),
            "curvature_d1": rng.uniform(-1, 1), "curvature_d2": rng.uniform(-1, 1), "torsion": rng.choice((-1, 1)) * rng.uniform(0.1, 2),
            "torsion_d1": rng.uniform(-1, 1), "torsion_d2": rng.uniform(-1, 1), "tension": rng.uniform(-1, 1),
            "tension_d1": rng.uniform(-1, 1), "bending_at_0": rng.uniform(0.3, 3), "curvature_at_0": rng.uniform(0.1, 2),
            "s": rng.uniform(0, 10), "lancret_w": rng.choice((-1, 1)) * rng.uniform(0.01, 1),
            "lancret_w_d1": rng.uniform(-1, 1), "lancret_w_d2": rng.uniform(-1, 1), "lancret_w_d3": rng.uniform(-1, 1),
            "lancret_w_at_0": rng.uniform(0.01, 1), "turning_angle": rng.uniform(-7, 7), "position_x": rng.uniform(-5, 5),
            "position_y": rng.uniform(-5, 5), "force_x": rng.uniform(-2, 2), "force_y": rng.uniform(-2, 2),
            "moment_at_0": rng.uniform(-2, 2), "moment_d1_at_0": rng.uniform(-1, 1), "moment_d2_at_0": rng.uniform(-1, 1),
            **{k: v if k in FIXED else v * rng.uniform(0.5, 2) for k, v in CONSTANTS.items()}}


def _lancret_square(v):
    """w^2 on the D = 0 closed form, as the branch's integration gives it."""
    return (1 + v["lancret_ratio"] ** 2) / (2 * v["lancret_energy"] * v["lancret_lambda"] ** 2) \
        + 2 * v["lancret_energy"] * (v["s"] - v["lancret_s0"]) ** 2


def _w_of(v, order=0):
    """w = 1 / sqrt(lambda tau_F) (inner branch) and w' from tau_F, tau_F'."""
    w = 1 / math.sqrt(v["lancret_lambda"] * v["torsion"])
    return w if order == 0 else -w * v["torsion_d1"] / (2 * v["torsion"])


POSITIVE_TORSION = ("inverse_helix_lancret", "inverse_helix_energy")  # tau_F^(-1/2): drawn positive


def _ring_stiffness(v):
    K = v["ring_curvature"]
    return v["ring_a0"] * math.cos(K * v["s"]) + v["ring_b0"] * math.sin(K * v["s"]) + v["ring_c0"] / K ** 2


# name: (the equation it solves, as printed in the paper, evaluated to a residual that must vanish)
ORACLES = {
    "generalized_helix_torsion": lambda v, f: f * v["bending"] - v["torsional_moment"],  # (tf_1) B tau_F = M3
    "generalized_helix_curvature": lambda v, f: f - v["lancret_ratio"] * v["torsional_moment"] / v["bending"],  # (kf_1)
    "generalized_helix_turning_rate": lambda v, f: f * math.sin(math.atan(v["lancret_ratio"]))
    - v["lancret_ratio"] * v["torsional_moment"] / v["bending"],  # theta' sin(alpha) = k_F
    "axis_angle": lambda v, f: math.tan(f) - v["lancret_ratio"],  # tan(alpha) = beta
    "initial_radius": lambda v, f: f - v["curvature_at_0"] * v["bending_at_0"] ** 2
    / (v["torsional_moment"] ** 2 + v["curvature_at_0"] ** 2 * v["bending_at_0"] ** 2),  # (X0)
    "lancret_ratio_of": lambda v, f: f * v["torsion"] - v["curvature"],  # (lan2) k_F = beta tau_F
    "twist_density": lambda v, f: v["twisting"] * f - v["torsional_moment"],  # (k3) C k3 = M3
    "twist_rate": lambda v, f: v["twisting"] * (f + v["torsion"]) - v["torsional_moment"],  # (hel_k3), (k3)
    "planar_curvature": lambda v, f: f * v["bending"] - v["moment_constant"],  # (solk_F) B k_F = c
    "ring_stiffness": lambda v, f: f - _ring_stiffness(v),  # (ring)
    "ring_tension": lambda v, f: f + v["ring_curvature"] ** 2 * (v["ring_a0"] * math.cos(v["ring_curvature"] * v["s"])
                                                                 + v["ring_b0"] * math.sin(v["ring_curvature"] * v["s"])),  # (f3per)
    "planar_tension": lambda v, f: f * v["curvature"] - (v["bending_d2"] * v["curvature"] + 2 * v["bending_d1"] * v["curvature_d1"]
                                                         + v["bending"] * v["curvature_d2"]),  # (f3) f3 k_F = (B k_F)''
    "helical_tension": lambda v, f: f - (v["bending_d2"] * v["torsion"] + 2 * v["bending_d1"] * v["torsion_d1"]
                                         + v["bending"] * v["torsion_d2"]) / v["torsion"]
    - v["torsion"] * (v["torsional_moment"] - v["bending"] * v["torsion"]),  # (f3_2)
    "force_normal": lambda v, f: f + v["bending_d1"] * v["curvature"] + v["bending"] * v["curvature_d1"],  # (F2) -(B k_F)'
    "force_binormal": lambda v, f: f - v["curvature"] * (v["torsional_moment"] - v["bending"] * v["torsion"]),  # (F2)
    "residual_dif_1": lambda v, f: f - (v["torsional_moment"] * v["curvature_d1"]
                                        - (v["bending_d1"] * v["curvature"] + v["bending"] * v["curvature_d1"]) * v["torsion"]
                                        - v["bending"] * v["curvature"] * v["torsion_d1"]
                                        - (v["bending_d1"] * v["curvature"] + v["bending"] * v["curvature_d1"]) * v["torsion"]),  # (dif_1)
    "residual_dif_2": lambda v, f: f - (v["bending_d2"] * v["curvature"] + 2 * v["bending_d1"] * v["curvature_d1"]
                                        + v["bending"] * v["curvature_d2"]
                                        + v["curvature"] * v["torsion"] * (v["torsional_moment"] - v["bending"] * v["torsion"])
                                        - v["tension"] * v["curvature"]),  # (dif_2)
    "residual_dif_3": lambda v, f: f - ((v["bending_d1"] * v["curvature"] + v["bending"] * v["curvature_d1"]) * v["curvature"]
                                        + v["tension_d1"]),  # (dif_3)
    "circular_helix_residual": lambda v, f: f + 2 * v["helix_curvature"] * v["helix_torsion"] * v["bending_d1"],  # (Blinha)
    # the branch off (sol1): B = lambda u (M3 - u)^2, w = M3 - u, tau_F = u / B, f3 from (f3_2)
    "lancret_w": lambda v, f: f - v["branch_sign"] * math.sqrt(_lancret_square(v)),
    "lancret_stiffness": lambda v, f: f - v["lancret_lambda"] * (v["torsional_moment"] - v["lancret_w"]) * v["lancret_w"] ** 2,
    "lancret_torsion": lambda v, f: f * v["lancret_lambda"] * v["lancret_w"] ** 2 - 1,
    "lancret_curvature": lambda v, f: f - v["lancret_ratio"] / (v["lancret_lambda"] * v["lancret_w"] ** 2),
    "lancret_turning_rate": lambda v, f: f * math.sin(math.atan(v["lancret_ratio"]))
    - v["lancret_ratio"] / (v["lancret_lambda"] * v["lancret_w"] ** 2),
    "lancret_tension": lambda v, f: f - (1 / (v["lancret_lambda"] * v["lancret_w"])
                                         - v["lancret_lambda"] * v["lancret_w"] ** 2 * v["lancret_w_d2"]),
    "lancret_initial_radius": lambda v, f: f - v["curvature_at_0"] / (v["curvature_at_0"] ** 2
                                                                       + (v["lancret_lambda"] * v["lancret_w_at_0"] ** 2) ** -2),
    "lancret_half_width": lambda v, f: f ** 2 - (v["torsional_moment"] ** 2 - _lancret_square({**v, "s": v["lancret_s0"]}))
    / (2 * v["lancret_energy"]),
    # the inhomogeneous elastica: (B theta')' = F . (sin, -cos), f3 = F . t, B k_F affine in the position
    "elastica_moment_rate": lambda v, f: f - (v["force_x"] * math.sin(v["turning_angle"]) - v["force_y"] * math.cos(v["turning_angle"])),
    "elastica_tension": lambda v, f: f - (v["force_x"] * math.cos(v["turning_angle"]) + v["force_y"] * math.sin(v["turning_angle"])),
    "inverse_stiffness": lambda v, f: f * v["curvature"] - (v["moment_at_0"] + v["force_x"] * v["position_y"]
                                                           - v["force_y"] * v["position_x"]),
    "inverse_force_x": lambda v, f: f * v["curvature_at_0"] - v["moment_d2_at_0"],
    "inverse_force_y": lambda v, f: f + v["moment_d1_at_0"],
    # a target helix backwards: (tf_1) B tau_F = M3; B = lambda (M3 - w) w^2 with tau_F = 1/(lambda w^2), w > 0
    "inverse_helix_free_stiffness": lambda v, f: f * v["torsion"] - v["torsional_moment"],
    "inverse_helix_lancret_stiffness": lambda v, f: f - v["lancret_lambda"] * (v["torsional_moment"] - _w_of(v)) * _w_of(v) ** 2,
    "inverse_helix_energy_residual": lambda v, f: f - (v["lancret_lambda"] * _w_of(v)) ** 2 * (
        _w_of(v, 1) ** 2 - 2 * v["lancret_energy"] - v["lancret_D"] / _w_of(v)
        + (1 + v["lancret_ratio"] ** 2) / (v["lancret_lambda"] * _w_of(v)) ** 2),  # (lancret_energy) times lambda q^2
    "lancret_force_magnitude": lambda v, f: f ** 2 - (2 * v["lancret_energy"] * v["lancret_ratio"] ** 2
                                                      + v["lancret_lambda"] ** 2 * v["lancret_D"] ** 2 / 4),
}
RING_DERIVATIVES = {"ring_stiffness_d2": lambda v, f: f + v["ring_curvature"] ** 2 * _ring_stiffness(v) - v["ring_c0"]}  # (eqB)


# checked in tests/generated/test_jacobi_kernels.py against a finite-difference linearisation of the statics
LINEARISED = {"jacobi_matrix", "jacobi_matrix_straight"}  # tests/generated/test_jacobi_kernels.py
SECOND_VARIATION = {"closed_density_matrix", "ring_mode_threshold"}  # tests/generated/test_closed_kernels.py


def test_every_kernel_has_an_independent_oracle():
    assert set(NAMES) == set(ORACLES) | set(DERIVATIVES) | LINEARISED | SECOND_VARIATION


@pytest.mark.parametrize("name", sorted(ORACLES) + sorted(RING_DERIVATIVES))
def test_a_kernel_solves_the_equation_it_comes_from(name):
    oracle = {**ORACLES, **RING_DERIVATIVES}[name]
    rng = random.Random(name)
    for _ in range(25):
        values = _draw(rng)
        if name.startswith(POSITIVE_TORSION):
            values["torsion"] = abs(values["torsion"])
        residual = oracle(values, _value(name, **values))
        scale = 1 + sum(abs(x) for x in values.values())
        assert abs(residual) <= 1e-12 * scale ** 4, (name, values, residual)
