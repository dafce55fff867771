"""A centerline problem in the turning-angle form, once in float64 and once in mpmath.

theta' = r(s), x' = t(theta) with t = (-sin a sin theta, sin a cos theta, cos a), x(0) = (x0, 0, 0):
the generalized helix (a = atan beta) and the planar curve (a = pi / 2). The float64 side comes
from the scene's fields (generated numpy kernels); the mpmath side from the generated mpmath
kernels and the profile evaluated at the working precision.
"""
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import mpmath

from generated import mpmath_kernels as mp_kernels
from simulate.scene.expressions import Profile, linear_coefficients
from simulate.families import fields as family_fields
from simulate.scene.features import breakpoints
from simulate.scene.schema import load

SCENES = Path(__file__).resolve().parents[1] / "scenes"


@dataclass
class Problem:
    name: str
    length: float
    turning_rate: Callable  # float64, vectorised
    curvature: Callable
    torsion: Callable
    axis_angle: float
    initial_radius: float
    high_precision: Callable  # () -> (rate(s), alpha, x0, B(s, order)) at the current mpmath precision
    linear: bool = False  # B linear or constant: the end point has a closed form
    breaks: tuple = ()  # initial panel edges around the dips of B (simulate.scene.features)
    bending: object = None  # the scene's Profile (its SymPy expression is `bending.expr`)


def _high_precision(scene, fields):
    profile, settings = scene.bending, scene.settings
    M3 = mpmath.mpf(scene.torsional_moment)
    if scene.family == "generalized-helix":
        ratio = mpmath.mpf(fields.constants["lancret_ratio"])
        if "initial_curvature" in settings:
            ratio = mp_kernels.lancret_ratio_of(mpmath.mpf(settings["initial_curvature"]),
                                                mp_kernels.generalized_helix_torsion(profile.high_precision(0), M3))
        def build():
            rate = lambda s: mp_kernels.generalized_helix_turning_rate(profile.high_precision(s), M3, ratio)
            curvature0 = mp_kernels.generalized_helix_curvature(profile.high_precision(0), M3, ratio)
            return rate, mp_kernels.axis_angle(ratio), mp_kernels.initial_radius(profile.high_precision(0), curvature0, M3), profile.high_precision
        return build
    if scene.family == "planar":  # a closed rod's c = 2 pi / int 1/B as the float64 fields computed it
        constant = mpmath.mpf(fields.constants["moment_constant"])
        def build():
            rate = lambda s: mp_kernels.planar_curvature(profile.high_precision(s), constant)
            return rate, mpmath.pi / 2, 1 / rate(0), profile.high_precision
        return build
    if scene.family == "ring":  # constant curvature K: the closed form of B constant
        K = mpmath.mpf(settings["curvature"])
        return lambda: ((lambda s: K), mpmath.pi / 2, 1 / K, lambda s, order=0: mpmath.mpf(1 if order == 0 else 0))
    if scene.family == "lancret":
        settings = {k: mpmath.mpf(v) for k, v in fields.constants.items()}
        ratio, lam = settings["lancret_ratio"], settings["lambda"]
        w = lambda s: mp_kernels.lancret_w(s, ratio, lam, settings["energy"], settings["s0"], settings["branch_sign"])
        def build():
            rate = lambda s: mp_kernels.lancret_turning_rate(ratio, w(s), lam)
            curvature0 = mp_kernels.lancret_curvature(ratio, w(0), lam)
            return rate, mp_kernels.axis_angle(ratio), mp_kernels.lancret_initial_radius(curvature0, w(0), lam), None
        return build
    if scene.family == "design" and "target_torsion" in settings:  # a helix: k_F = beta tau_F, theta' = k_F / sin(alpha)
        torsion, ratio = settings["target"], mpmath.mpf(settings["lancret_ratio"])
        def build():
            alpha = mp_kernels.axis_angle(ratio)
            rate = lambda s: ratio * torsion.high_precision(s) / mpmath.sin(alpha)
            tau0 = torsion.high_precision(0)
            return rate, alpha, mp_kernels.lancret_initial_radius(ratio * tau0, tau0 ** -0.5, 1), None
        return build
    if scene.family == "design" and isinstance(settings.get("target"), Profile):  # the scene's own B is FamilyBending
        target = settings["target"]
        def build():
            return (lambda s: target.high_precision(s)), mpmath.pi / 2, 1 / target.high_precision(0), None
        return build
    raise ValueError(f"scene {scene.name}: the bench handles the generalized-helix, open planar, lancret and planar "
                     f"design families, not {scene.family!r}")


def problem(scene, name=None):
    fields = family_fields(scene)
    given = scene.bending is not None and scene.family not in ("lancret", "design", "ring")  # else the family brings its own B
    return Problem(name or scene.name, scene.length, fields.turning_rate, fields.curvature, fields.torsion,
                   fields.axis_angle, fields.initial_radius, _high_precision(scene, fields),
                   scene.family == "ring" or (given and linear_coefficients(scene.bending) is not None),
                   tuple(breakpoints(scene.bending, scene.length)) if given else (), scene.bending)


def shipped(name, length=None, label=None):
    """The problem of a shipped scene, optionally with another length."""
    scene = load(SCENES / f"{name}.toml")
    if length is not None:
        scene = dataclasses.replace(scene, length=float(length))
    return problem(scene, label)


def tangent(theta, alpha):
    sa = mpmath.sin(alpha)
    return (-sa * mpmath.sin(theta), sa * mpmath.cos(theta), mpmath.cos(alpha))

