"""Each family's curvature, torsion, tension and geometry, evaluated with the generated kernels."""
import math
from dataclasses import dataclass
from typing import Callable

import numpy

from generated import numpy_kernels as kernels

from .errors import SceneError
from .features import breakpoints
from .spectral import antiderivative


@dataclass
class Fields:
    curvature: Callable
    curvature_d1: Callable
    curvature_d2: Callable
    torsion: Callable
    torsion_d1: Callable
    tension: Callable
    tension_d1: Callable
    bending: Callable  # B^(order)(s)
    turning_rate: Callable  # theta' of the tangent about the axis
    axis_angle: float
    initial_radius: float
    constants: dict
    equilibrium_residual: Callable = None  # the residual that decides a family that may fail
    equilibrium_source: str = ""
    admissible: list = None  # where the family's own B is positive, when the family brings B


def _zeros(points):
    return numpy.zeros_like(numpy.asarray(points, dtype=float))


def generalized_helix(scene):
    B, M3 = scene.bending, scene.torsional_moment
    if "lancret_ratio" in scene.settings:
        ratio = scene.settings["lancret_ratio"]
    else:
        ratio = float(kernels.lancret_ratio_of(scene.settings["initial_curvature"], kernels.generalized_helix_torsion(B(0.0), M3)))
    curvature = lambda x: kernels.generalized_helix_curvature(B(x), M3, ratio)
    if float(curvature(0.0)) <= 0:
        raise SceneError(f"scene {scene.path.name}: [solution]", f"k_F = beta M3 / B must be positive (beta = {ratio:g}, M3 = {M3:g})")
    return Fields(
        curvature=curvature,
        curvature_d1=lambda x: kernels.generalized_helix_curvature_d1(B(x), B(x, 1), M3, ratio),
        curvature_d2=lambda x: kernels.generalized_helix_curvature_d2(B(x), B(x, 1), B(x, 2), M3, ratio),
        torsion=lambda x: kernels.generalized_helix_torsion(B(x), M3),
        torsion_d1=lambda x: kernels.generalized_helix_torsion_d1(B(x), B(x, 1), M3),
        tension=_zeros, tension_d1=_zeros, bending=B,
        turning_rate=lambda x: kernels.generalized_helix_turning_rate(B(x), M3, ratio),
        axis_angle=float(kernels.axis_angle(ratio)),
        initial_radius=float(kernels.initial_radius(B(0.0), curvature(0.0), M3)),
        constants={"lancret_ratio": ratio, "torsional_moment": M3},
    )


def planar(scene):
    B, M3 = scene.bending, scene.torsional_moment
    settings = scene.settings
    if settings.get("closed"):
        # int 1/B ~ L / B: asked to 1e-13 relative, and refused when that cannot be vouched for
        compliance = antiderivative(lambda x: 1.0 / B(x)[None, :], scene.length, 1e-13 * scene.length,
                                    breakpoints=breakpoints(B, scene.length), max_nodes=scene.max_nodes)
        if not compliance.converged:
            raise SceneError(f"scene {scene.path.name}: [solution] closed",
                             f"the compliance int_0^L ds/B needed for c = 2 pi / int 1/B is not resolved: {compliance.note}")
        constant = 2 * math.pi / float(compliance(numpy.array([scene.length]))[0, 0])
    elif "moment_constant" in settings:
        constant = settings["moment_constant"]
    else:
        constant = settings["initial_curvature"] * float(B(0.0))
    curvature = lambda x: kernels.planar_curvature(B(x), constant)
    curvature_d1 = lambda x: kernels.planar_curvature_d1(B(x), B(x, 1), constant)
    fields = Fields(
        curvature=curvature, curvature_d1=curvature_d1,
        curvature_d2=lambda x: kernels.planar_curvature_d2(B(x), B(x, 1), B(x, 2), constant),
        torsion=_zeros, torsion_d1=_zeros, tension=_zeros, tension_d1=_zeros, bending=B,
        turning_rate=curvature, axis_angle=math.pi / 2, initial_radius=1.0 / float(curvature(0.0)),
        constants={"moment_constant": constant, "torsional_moment": M3},
    )
    if M3 != 0:  # k_F = c/B solves (dif_1) only for M3 = 0 or constant B
        fields.equilibrium_residual = lambda x: kernels.residual_dif_1(B(x), B(x, 1), curvature(x), curvature_d1(x), _zeros(x), _zeros(x), M3)
        fields.equilibrium_source = "(dif_1) = M3 k_F'"
    return fields


def ring(scene):
    settings = scene.settings
    K = settings["curvature"]
    a0, b0 = settings.get("a0", 0.0), settings.get("b0", 0.0)
    c0 = settings.get("c0", K * K)
    functions = (kernels.ring_stiffness, kernels.ring_stiffness_d1, kernels.ring_stiffness_d2)
    def bending(x, order=0):
        x = numpy.asarray(x, dtype=float)
        return functions[order](x, K, a0, b0, c0) if order == 0 else functions[order](x, K, a0, b0)
    points = numpy.linspace(0, scene.length, 4001)
    if not numpy.all(bending(points) > 0):
        first = points[numpy.argmax(bending(points) <= 0)]
        raise SceneError(f"scene {scene.path.name}: [solution]", f"the ring stiffness (ring) is not positive on [0, {scene.length:g}] (first at s = {first:.6g})")
    constant = lambda x: numpy.full_like(numpy.asarray(x, dtype=float), K)
    return Fields(
        curvature=constant, curvature_d1=_zeros, curvature_d2=_zeros, torsion=_zeros, torsion_d1=_zeros,
        tension=lambda x: kernels.ring_tension(x, K, a0, b0), tension_d1=lambda x: kernels.ring_tension_d1(x, K, a0, b0),
        bending=bending, turning_rate=constant, axis_angle=math.pi / 2, initial_radius=1.0 / K,
        constants={"ring_curvature": K, "ring_a0": a0, "ring_b0": b0, "ring_c0": c0, "torsional_moment": scene.torsional_moment},
    )


def circular_helix(scene):
    kappa, torsion = scene.settings["curvature"], scene.settings["torsion"]
    B, M3 = scene.bending, scene.torsional_moment
    ratio = float(kernels.lancret_ratio_of(kappa, torsion))
    alpha = float(kernels.axis_angle(ratio))
    full = lambda value: (lambda x: numpy.full_like(numpy.asarray(x, dtype=float), value))
    return Fields(
        curvature=full(kappa), curvature_d1=_zeros, curvature_d2=_zeros, torsion=full(torsion), torsion_d1=_zeros,
        # f3 from (f3_2), which is (dif_2) solved on a Lancret helix; here tau_F is constant
        tension=lambda x: kernels.helical_tension(B(x), B(x, 1), B(x, 2), torsion, 0.0, 0.0, M3),
        tension_d1=lambda x: kernels.helical_tension_d1(B(x), B(x, 1), B(x, 2), B(x, 3), torsion, 0.0, 0.0, 0.0, M3),
        bending=B, turning_rate=full(kappa / math.sin(alpha)), axis_angle=alpha,
        # (X0) with tau_F = M3 / B: the radius of the circular helix, with B = 1 and M3 = tau_F
        initial_radius=float(kernels.initial_radius(1.0, kappa, torsion)),
        constants={"helix_curvature": kappa, "helix_torsion": torsion, "lancret_ratio": ratio},
        equilibrium_residual=lambda x: kernels.circular_helix_residual(B(x, 1), kappa, torsion),
        equilibrium_source="(Blinha): -2 k_F tau_F B'",
    )


def straight(scene):
    return Fields(curvature=_zeros, curvature_d1=_zeros, curvature_d2=_zeros, torsion=_zeros, torsion_d1=_zeros,
                  tension=_zeros, tension_d1=_zeros, bending=scene.bending, turning_rate=_zeros, axis_angle=0.0,
                  initial_radius=0.0, constants={"torsional_moment": scene.torsional_moment})


def _kernel(name, values):
    """A generated kernel called with the values it takes, by argument name."""
    return getattr(kernels, name)(**{argument: values[argument] for argument in kernels.ARGUMENTS[name]})


def _named(stem, order):
    return stem if order == 0 else f"{stem}_d{order}"


def lancret_admissible(scene, constants):
    """The intervals of s where B = lambda u w^2 > 0 (u = M3 - w > 0), as [low, high] with None for infinity."""
    M3, s0, sign = scene.torsional_moment, constants["lancret_s0"], constants["branch_sign"]
    half = float(_kernel("lancret_half_width", constants))  # |w| = |M3| at s0 -+ half; nan: |w| > |M3| everywhere
    if sign > 0:  # 0 < w: u > 0 exactly where w < M3
        return [] if not half > 0 else [[s0 - half, s0 + half]]
    if M3 >= 0 or not half > 0:  # w < 0 <= M3, or |w| > |M3| throughout
        return [[None, None]]
    return [[None, s0 - half], [s0 + half, None]]


def _inside(intervals, length):
    low = lambda a: -math.inf if a is None else a
    high = lambda b: math.inf if b is None else b
    return any(low(a) < 0 and length < high(b) for a, b in intervals)


def lancret(scene):
    settings, M3 = scene.settings, scene.torsional_moment
    where = f"scene {scene.path.name}: [solution]"
    sign = 1.0 if settings["branch"] == "inner" else -1.0
    constants = {"torsional_moment": M3, "lancret_ratio": settings["lancret_ratio"], "lancret_lambda": settings["lambda"],
                 "lancret_energy": settings["energy"], "lancret_D": settings["D"], "lancret_s0": settings["s0"],
                 "branch_sign": sign}
    admissible = lancret_admissible(scene, constants)
    if not _inside(admissible, scene.length):
        shown = ", ".join(f"({'-inf' if a is None else f'{a:.6g}'}, {'inf' if b is None else f'{b:.6g}'})" for a, b in admissible)
        raise SceneError(where, f"B = lambda (M3 - w) w^2 is positive only for s in {shown or 'no interval'} "
                                f"({settings['branch']} branch); the rod [0, {scene.length:g}] is not inside")

    def w(x, order=0):
        return _kernel(_named("lancret_w", order), {**constants, "s": numpy.asarray(x, dtype=float)})

    def on_w(stem, order, x, highest):
        values = dict(constants)
        for k in range(highest + 1):
            values[_named("lancret_w", k)] = w(x, k)
        return _kernel(_named(stem, order), values)

    bending = lambda x, order=0: on_w("lancret_stiffness", order, x, order)
    curvature0 = float(on_w("lancret_curvature", 0, numpy.array([0.0]), 0)[0])
    return Fields(
        curvature=lambda x: on_w("lancret_curvature", 0, x, 0),
        curvature_d1=lambda x: on_w("lancret_curvature", 1, x, 1),
        curvature_d2=lambda x: on_w("lancret_curvature", 2, x, 2),
        torsion=lambda x: on_w("lancret_torsion", 0, x, 0),
        torsion_d1=lambda x: on_w("lancret_torsion", 1, x, 1),
        tension=lambda x: on_w("lancret_tension", 0, x, 2),
        tension_d1=lambda x: on_w("lancret_tension", 1, x, 3),
        bending=bending,
        turning_rate=lambda x: on_w("lancret_turning_rate", 0, x, 0),
        axis_angle=float(kernels.axis_angle(settings["lancret_ratio"])),
        initial_radius=float(_kernel("lancret_initial_radius", {**constants, "curvature_at_0": curvature0,
                                                                 "lancret_w_at_0": float(w(numpy.array([0.0]))[0])})),
        constants={"lambda": settings["lambda"], "energy": settings["energy"], "D": settings["D"], "s0": settings["s0"],
                   "lancret_ratio": settings["lancret_ratio"], "branch_sign": sign, "torsional_moment": M3,
                   "force_magnitude": float(_kernel("lancret_force_magnitude", constants))},
        admissible=admissible,
    )


FAMILIES = {"generalized-helix": generalized_helix, "planar": planar, "ring": ring,
            "circular-helix": circular_helix, "straight": straight, "lancret": lancret}


def fields(scene):
    return FAMILIES[scene.family](scene)
