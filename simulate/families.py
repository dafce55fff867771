"""Each family's curvature, torsion, tension and geometry, evaluated with the generated kernels."""
import math
from dataclasses import dataclass
from typing import Callable

import numpy

from generated import numpy_kernels as kernels

from .solvers.centerline import Curve
from .scene.errors import SceneError
from .scene.features import breakpoints
from .scene.rounding import UNIT
from .solvers.spectral import PANEL_LENGTH, antiderivative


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
    equilibrium_bound: Callable = None  # a bound on the residual's rounding: a residual inside it is zero
    admissible: list = None  # where the family's own B is positive, when the family brings B
    curve: object = None  # the turning angle and canonical centerline, when the family computes them itself
    straight: bool = False  # k_F = 0 identically, by the family's own data (the stability test uses jac_straight)
    refined: Callable = None  # the same equilibrium on a finer mesh, when the family computes it numerically
    warnings: tuple = ()  # what the family's construction could not do as asked (a noisy target fitted to its noise)
    unit: float = 1.0  # the scene's length unit (length_unit): first meshes and the feature scan are set in it


def _zeros(points):  # float64, or extended precision kept
    return numpy.zeros_like(points if getattr(points, "dtype", None) == numpy.longdouble else numpy.asarray(points, dtype=float))


def generalized_helix(scene):
    B, M3 = scene.bending, scene.torsional_moment
    at_0 = float(B(0.0))
    if "lancret_ratio" in scene.settings:
        ratio = scene.settings["lancret_ratio"]
    else:
        ratio = float(kernels.lancret_ratio_of(scene.settings["initial_curvature"], kernels.generalized_helix_torsion(at_0, M3)))
    curvature = lambda x: kernels.generalized_helix_curvature(B(x), M3, ratio)
    curvature_0 = float(kernels.generalized_helix_curvature(at_0, M3, ratio))
    if curvature_0 <= 0:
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
        initial_radius=float(kernels.initial_radius(at_0, curvature_0, M3)),
        constants={"lancret_ratio": ratio, "torsional_moment": M3},
    )


def planar(scene):
    B, M3 = scene.bending, scene.torsional_moment
    settings = scene.settings
    if settings.get("closed"):
        # int 1/B ~ L mean(1/B): asked to 1e-13 relative, and refused when that cannot be vouched for
        size = scene.length * float(numpy.mean(1.0 / B(numpy.linspace(0.0, scene.length, 257))))
        unit = length_unit(scene)
        compliance = antiderivative(lambda x: 1.0 / B(x)[None, :], scene.length, 1e-13 * size, panel_length=PANEL_LENGTH * unit,
                                    breakpoints=breakpoints(B, scene.length, unit=unit), max_nodes=scene.max_nodes)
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
        fields.equilibrium_bound = lambda x: _planar_residual_bound(B, constant, M3, x)
    return fields


def _planar_residual_bound(B, constant, M3, x):
    """Rounding bound of (dif_1) = M3 k_F' = -M3 c B' / B^2 (tau_F = 0 makes its other terms exact zeros),
    from the bounds of B and B' (simulate.scene.rounding) and the four roundings of the kernel."""
    value, slope = B(x), B(x, 1)
    value_error, slope_error = B.rounding_bound(x), B.rounding_bound(x, 1)
    low = numpy.maximum(value - value_error, 0.0)  # B > 0 is proved; 1 / B^2 moves by at most this
    with numpy.errstate(divide="ignore", invalid="ignore"):
        inverse_square_error = numpy.where(low > 0, 1.0 / low ** 2 - 1.0 / value ** 2, numpy.inf)
        bound = abs(M3 * constant) * (slope_error / value ** 2 + numpy.abs(slope) * inverse_square_error)
        return bound + 5 * UNIT * numpy.abs(M3 * constant * slope / value ** 2)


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
        # k_F and tau_F are the scene's numbers, exact; B' carries its rounding, the kernel three products
        equilibrium_bound=lambda x: numpy.abs(2 * kappa * torsion) * (B.rounding_bound(x, 1) + 4 * UNIT * numpy.abs(B(x, 1))),
    )


def straight(scene):
    pull = scene.settings.get("tension", 0.0)  # F = F_t t: any constant axial force keeps the straight rod in equilibrium
    tension = (lambda x: numpy.full_like(numpy.asarray(x, dtype=float), pull)) if pull else _zeros
    return Fields(curvature=_zeros, curvature_d1=_zeros, curvature_d2=_zeros, torsion=_zeros, torsion_d1=_zeros,
                  tension=tension, tension_d1=_zeros, bending=scene.bending, turning_rate=_zeros, axis_angle=0.0,
                  initial_radius=0.0, constants={"torsional_moment": scene.torsional_moment, "tension": float(pull)},
                  straight=True)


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

    def w(x, order=0):  # float64, or extended precision kept
        x = x if getattr(x, "dtype", None) == numpy.longdouble else numpy.asarray(x, dtype=float)
        return _kernel(_named("lancret_w", order), {**constants, "s": x})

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


def _elastica_fields(scene, bending, moment, angle, fx, fy):
    """Curvature, its derivatives and the force of a planar M3 = 0 curve with v = B k_F and theta given."""
    rate = lambda x: kernels.elastica_moment_rate(angle(x), fx, fy)  # v'
    curvature = lambda x: moment(x) / bending(x)
    curvature_d1 = lambda x: (rate(x) - bending(x, 1) * curvature(x)) / bending(x)
    tension = lambda x: kernels.elastica_tension(angle(x), fx, fy)
    second = lambda x: curvature(x) * tension(x)  # v'' = k_F F . t
    return dict(
        curvature=curvature, curvature_d1=curvature_d1,
        curvature_d2=lambda x: (second(x) - bending(x, 2) * curvature(x) - 2 * bending(x, 1) * curvature_d1(x)) / bending(x),
        torsion=_zeros, torsion_d1=_zeros, tension=tension, tension_d1=lambda x: -curvature(x) * rate(x),
        bending=bending, turning_rate=curvature, axis_angle=math.pi / 2)


def elastica(scene):
    from .solvers.elastica import StepBudget, forward, start_force

    B, settings = scene.bending, scene.settings
    k0 = settings["initial_curvature"]
    if "force" in settings:
        fx, fy = settings["force"]
    else:
        at0 = numpy.array([0.0])
        fx, fy = start_force([float(B(at0, k)[0]) for k in range(3)],
                             (k0, settings["initial_curvature_d1"], settings["initial_curvature_d2"]))
    try:
        path = forward(B, k0, fx, fy, scene.length, scene.tolerance, scene.samples)
    except StepBudget as error:
        raise SceneError(f"scene {scene.path.name}: [solution]", f"the elastica is refused: {error}") from None
    v0 = float(B(numpy.array([0.0]))[0]) * k0
    x, y = path.state[2], path.state[3]
    balance = float(numpy.max(numpy.abs(path.state[1] - kernels.inverse_stiffness(1.0, x, y, fx, fy, v0))))
    def position(points):
        across, along = path.position(points)
        return numpy.stack([-along, across, numpy.zeros_like(across)])  # start at the origin, t0 = y, n0 = -x
    note = path.note
    shape = Curve(path.angle, position, "Runge-Kutta 4 on (elastica_angle), mesh doubled to tolerance",
                          path.error, 4 * path.steps, path.converged, note)
    straight = k0 == 0 and fy == 0  # theta = 0 solves (elastica_angle) exactly: the straight rod under F_t = fx

    def refined():  # the same elastica on twice the steps (forward's first mesh set to this one's, no tolerance)
        finer = forward(B, k0, fx, fy, scene.length, math.inf, path.steps + 1)
        return Fields(**_elastica_fields(scene, B, finer.moment, finer.angle, fx, fy), initial_radius=0.0, constants={})
    return Fields(**_elastica_fields(scene, B, path.moment, path.angle, fx, fy), initial_radius=0.0,
                  constants={"force_x": fx, "force_y": fy, "moment_at_0": v0, "force_magnitude": math.hypot(fx, fy),
                             "moment_balance_residual": balance, "steps": path.steps},
                  curve=shape, straight=straight, refined=None if straight else refined)


def _helix_design(scene):
    """B for a target generalized helix: M3 / tau_F (free standing), or the Lancret family when tau_F fits it."""
    settings, M3, length = scene.settings, scene.torsional_moment, scene.length
    where = f"scene {scene.path.name}: [solution]"
    torsion, ratio = settings["target"], settings["lancret_ratio"]
    torsion.check_positive(length)  # proved on [0, L], as every stiffness is
    dense = numpy.linspace(0.0, length, max(4001, 4 * scene.samples))
    values = torsion(dense)
    constants = {"lancret_ratio": ratio, "torsional_moment": M3}
    if settings["branch"] == "free":
        names, extra = "inverse_helix_free_stiffness", {}
    else:
        lam = settings["lambda"]
        names, extra = "inverse_helix_lancret_stiffness", {"lancret_lambda": lam}
        residual = lambda energy_, d: _kernel("inverse_helix_energy_residual", {
            "torsion": values, "torsion_d1": torsion(dense, 1), "lancret_ratio": ratio, "lancret_lambda": lam,
            "lancret_energy": energy_, "lancret_D": d})
        base = residual(0.0, 0.0)  # affine in (E, D): the columns are the differences
        # E and D in units where their terms, 2 E lambda / tau_F and D lambda^(3/2) / sqrt(tau_F), are of the
        # size 1 + beta^2 of the others, so that no column is lost in rounding, whatever the units
        typical = float(numpy.median(values))
        units = numpy.array([(1 + ratio ** 2) * typical / (2 * lam), (1 + ratio ** 2) * typical ** 0.5 / lam ** 1.5])
        design_matrix = numpy.stack([residual(units[0], 0.0) - base, residual(0.0, units[1]) - base], axis=1)
        scaled, *_ = numpy.linalg.lstsq(design_matrix, -base, rcond=None)
        energy_, d = scaled * units
        misfit = float(numpy.max(numpy.abs(residual(energy_, d)))) / (1 + ratio ** 2)
        if not misfit <= 1e-8:
            raise SceneError(f"{where} branch", f"the target torsion is not on the Lancret family: (inverse_helix_energy) "
                                                f"misses by {misfit:.3g} (relative to 1 + beta^2) at its best E, D; "
                                                "branch = 'free' (B = M3 / tau_F) fits every torsion")
        constants.update({"energy": float(energy_), "D": float(d), "lambda": lam, "energy_fit_residual": misfit})

    def bending(x, order=0):
        x = numpy.asarray(x, dtype=float)
        arguments = {"torsion": torsion(x), "torsional_moment": M3, **extra}
        arguments.update({f"torsion_d{k}": torsion(x, k) for k in range(1, order + 1)})
        return _kernel(names if order == 0 else f"{names}_d{order}", arguments)

    designed = bending(dense)
    if not numpy.all(designed > 0):
        first = dense[numpy.argmax(~(designed > 0))]
        raise SceneError(f"{where} branch", f"B = {float(bending(numpy.array([first]))[0]):.6g} at s = {first:.6g} is not positive")
    constants.update({"stiffness_min": float(designed.min()), "stiffness_max": float(designed.max())})
    alpha = float(kernels.axis_angle(ratio))
    curvature = lambda x: ratio * torsion(x)
    at0 = numpy.array([0.0])
    kappa0, tau0 = float(curvature(at0)[0]), float(torsion(at0)[0])
    return Fields(
        curvature=curvature, curvature_d1=lambda x: ratio * torsion(x, 1), curvature_d2=lambda x: ratio * torsion(x, 2),
        torsion=lambda x: torsion(x), torsion_d1=lambda x: torsion(x, 1),
        tension=lambda x: kernels.helical_tension(bending(x), bending(x, 1), bending(x, 2), torsion(x), torsion(x, 1), torsion(x, 2), M3),
        tension_d1=lambda x: kernels.helical_tension_d1(bending(x), bending(x, 1), bending(x, 2), bending(x, 3), torsion(x),
                                                        torsion(x, 1), torsion(x, 2), torsion(x, 3), M3),
        bending=bending, turning_rate=lambda x: curvature(x) / math.sin(alpha), axis_angle=alpha,
        # (lancret_initial_radius), k_F(0) / (k_F(0)^2 + tau_F(0)^2), with lambda w(0)^2 = 1 / tau_F(0)
        initial_radius=float(_kernel("lancret_initial_radius", {"curvature_at_0": kappa0, "lancret_w_at_0": tau0 ** -0.5,
                                                                 "lancret_lambda": 1.0})),
        constants=constants)


def design(scene):
    if "target_torsion" in scene.settings:
        return _helix_design(scene)
    from .solvers.centerline import spectral_curve
    from .solvers.elastica import closest_to_uniform, design_basis, fit_target, fit_tolerance, start_force

    settings, length = scene.settings, scene.length
    where = f"scene {scene.path.name}: [solution]"
    target = settings["target"]
    constants, notes = {}, []
    if isinstance(target, tuple):  # samples from a CSV file
        wanted = fit_tolerance(target, length, scene.tolerance)
        target = fit_target(target, length, wanted)
        constants.update({"fit_residual": target.residual, "fit_degree": target.degree, "fit_tolerance": wanted})
        if target.noise > 0:
            constants["fit_noise"] = target.noise
            notes.append(f"target_csv: no Chebyshev fit meets {wanted:.3g} at every sample; the samples "
                         f"scatter by about {target.noise:.3g} (their noise level), so k_F was fitted to that level "
                         f"(degree {target.degree}, largest miss {target.residual:.3g}): k_F and B are known to about "
                         f"{target.noise:.3g} only")
    else:
        target.check_positive(length)
    dense = numpy.linspace(0.0, length, max(4001, 4 * scene.samples))
    if not numpy.all(target(dense) > 0):
        first = dense[numpy.argmax(~(target(dense) > 0))]
        noise = f" (the samples' noise level is about {target.noise:.3g})" if getattr(target, "noise", 0) else ""
        raise SceneError(f"{where} {'target_csv' if 'target_csv' in settings else 'target_curvature'}",
                         f"the target curvature must be positive: k_F = {float(target(numpy.array([first]))[0]):.6g} at "
                         f"s = {first:.6g}{noise}")
    x0 = 1.0 / float(target(numpy.array([0.0]))[0])
    shape = spectral_curve(target, math.pi / 2, x0, length, scene.tolerance, scene.max_nodes, unit=length_unit(scene))
    angle = shape.angle

    def coordinates(points):
        canonical = shape.position(points)
        return canonical[1], x0 - canonical[0]  # X along t0 = y, Y along n0 = -x

    basis = lambda points: design_basis(target(points), coordinates(points))
    if settings["member"] == "initial":
        at0 = numpy.array([0.0])
        b0, b1, b2 = settings["B0"], settings["B0_d1"], settings["B0_d2"]
        k = [float(target(at0, order)[0]) for order in range(3)]
        fx, fy = start_force((b0, b1, b2), k)
        v0 = b0 * k[0]
    else:
        value = settings.get("uniform_value", 1.0)
        v0, fx, fy = (float(c) for c in closest_to_uniform(basis(dense), numpy.ones_like(dense), value))
    moment = lambda x: kernels.inverse_stiffness(1.0, *coordinates(x), fx, fy, v0)
    rate = lambda x: kernels.elastica_moment_rate(angle(x), fx, fy)

    def bending(x, order=0):
        x = numpy.asarray(x, dtype=float)
        k = target(x)
        value = moment(x) / k
        if order == 0:
            return value
        first = (rate(x) - value * target(x, 1)) / k
        if order == 1:
            return first
        second = k * kernels.elastica_tension(angle(x), fx, fy)  # v''
        return (second - 2 * first * target(x, 1) - value * target(x, 2)) / k

    designed = bending(dense)
    if not numpy.all(designed > 0):
        first = dense[numpy.argmax(~(designed > 0))]
        raise SceneError(f"{where} member", f"the {settings['member']} member B = (v0 + F_x Y - F_y X) / k_F is not positive: "
                                            f"B = {float(bending(numpy.array([first]))[0]):.6g} at s = {first:.6g}; the member "
                                            "with F = 0, B = v0 / k_F, is positive for every positive target")
    constants.update({"moment_at_0": v0, "force_x": fx, "force_y": fy, "force_magnitude": math.hypot(fx, fy),
                      "stiffness_min": float(designed.min()), "stiffness_max": float(designed.max())})
    fields = _elastica_fields(scene, bending, moment, angle, fx, fy)
    fields["curvature"] = lambda x: target(x)
    fields["curvature_d1"] = lambda x: target(x, 1)
    fields["curvature_d2"] = lambda x: target(x, 2)
    fields["turning_rate"] = fields["curvature"]
    return Fields(**fields, initial_radius=x0, constants=constants, curve=shape, warnings=tuple(notes))


FAMILIES = {"generalized-helix": generalized_helix, "planar": planar, "ring": ring,
            "circular-helix": circular_helix, "straight": straight, "lancret": lancret, "elastica": elastica,
            "design": design}


def fields(scene):
    found = FAMILIES[scene.family](scene)
    found.unit = length_unit(scene, found)
    return found


# The scene's length unit u = 2^round(log2(REFERENCE_CURVATURE / kappa)), kappa the curve's largest turning
# rate, and at least TURN / L: a change of units of length by 2^k changes u by 2^k, so the meshes,
# which are set in u, are the same (bit for bit), and any other factor gives those of the nearest power of
# two. REFERENCE_CURVATURE puts the turning rates of the shipped scenes that integrate (0.21-0.4) at u = 1.
REFERENCE_CURVATURE = 0.29
TURN = 2 * math.pi  # a rod that turns by less than a turn is meshed as one that turns once (a straight rod too)
SQRT_HALF = math.sqrt(0.5)
PROBE = 257  # points of [0, L] where the turning rate is sampled
WINDOW = 5  # ... and its largest value taken over running medians of this many points


def length_unit(scene, found=None):
    """u, a power of two (see REFERENCE_CURVATURE), from the scene's curvature scale; `found`: the
    family's fields, when already built."""
    kappa = max(curvature_scale(scene, found), TURN / scene.length)
    mantissa, exponent = math.frexp(REFERENCE_CURVATURE / kappa)  # log2 rounded on the exponent: exact under 2^k
    return math.ldexp(1.0, exponent - (mantissa < SQRT_HALF))


def scale_from_scene(scene):
    """The families whose fields cost an integral (design, closed planar, elastica): their curvature
    scale comes from the scene alone, so that the node budget is checked before that integral."""
    return scene.family in ("design", "elastica") or scene.family == "planar" and scene.settings.get("closed") is True


def curvature_scale(scene, found=None):
    """The largest |theta'| of the family's curve on a probe of [0, L] (of its running medians, so that
    a narrow spike does not set the unit of the whole rod; 0 where it is not finite), from
    the scene alone where the fields cost an integral: a design's target, a closed planar rod's
    k_F = c / B with c = 2 pi / int 1/B from the probe's mean, the elastica's own scale."""
    settings, probe = scene.settings, numpy.linspace(0.0, scene.length, PROBE)
    if scene.family == "design":
        target = settings["target"]
        if isinstance(target, tuple):  # samples from a CSV file
            rates = numpy.array([k for _, k in target], dtype=float)
        else:
            rates = target(probe) * (math.hypot(1.0, settings["lancret_ratio"]) if "target_torsion" in settings else 1.0)
    elif scene.family == "planar" and settings.get("closed"):
        inverse = 1.0 / scene.bending(probe)
        rates = 2 * math.pi / (scene.length * numpy.mean(inverse)) * inverse
    elif scene.family == "elastica":
        force = math.hypot(*settings.get("force", (0.0, 0.0)))
        rates = numpy.array([settings["initial_curvature"], math.sqrt(force / abs(float(scene.bending(probe[:1])[0])))])
    else:
        rates = (found or FAMILIES[scene.family](scene)).turning_rate(probe)
    rates = numpy.abs(numpy.asarray(rates, dtype=float))
    rates = rates[numpy.isfinite(rates)]
    if rates.size >= WINDOW:  # a spike over at most two probe points is the feature scan's: it grades the mesh there
        rates = numpy.median(numpy.lib.stride_tricks.sliding_window_view(rates, WINDOW), axis=1)
    return float(rates.max()) if rates.size else 0.0
