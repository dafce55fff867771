"""Compute what a scene asks for, in memory: one small function per quantity of the plan's graph.

`validate(scene)` refuses, before any work, everything a run would refuse (positivity and
finiteness proved on [0, L], the work budget); `compute(scene)` then runs the plan and returns a
`Result`. Nothing here touches the disk (simulate.run writes the folder).
"""
import dataclasses
import math
import time
import weakref

import numpy

from generated import numpy_kernels as kernels

from .solvers.centerline import canonical_frame, curve, placement, rate_kind
from .scene.errors import SceneError
from .scene.expressions import Profile
from .scene.formula import degree, parse
from .families import fields as family_fields, length_unit, scale_from_scene
from .scene.features import breakpoints
from .plan import GRAPH, plan
from .scene.schema import WANTS, Scene, check, check_wants, nearest
from .solvers.spectral import DEGREE, PANEL_LENGTH, antiderivative, one_blas_thread
from .solvers.stability import RELATIVE_TARGET, Refused, critical_length, inherit, jacobi_matrix
from .solvers import closed_stability
from .scene.schema import closes
from .scene import units as scene_units

EQUILIBRIUM, NOT_EQUILIBRIUM = "equilibrium", "not-an-equilibrium"
EPSILON = float(numpy.finfo(float).eps)
MAX_SAMPLE_VALUES = 10**8  # samples x columns held in memory at once


class State:
    """What the quantity functions share: the scene, its fields, the samples, what is decided once per
    scene (`decided`, kept between calls) and what is computed."""

    def __init__(self, scene, prepared):
        self.scene, self.fields, self.s, self.decided = scene, prepared.fields, prepared.samples, prepared.decided
        self.values, self.tables, self.computed, self.warnings = {}, {}, {}, list(prepared.fields.warnings)
        self.verdict = EQUILIBRIUM

    def record(self, name, method, started, error=None, evaluations=None):
        if error is not None:
            error = abs(float(error))  # an error estimate is a magnitude
        self.computed[name] = {"method": method, "error_estimate": error,
                               "seconds": round(time.perf_counter() - started, 6), "evaluations": evaluations}

    def table(self, name, header, columns):
        """Keep a table (s first), refusing values that are not finite rather than writing them."""
        stacked = numpy.empty((len(columns), self.s.size))
        for row, column in zip(stacked, columns):
            row[...] = column  # a constant column broadcasts
        self.keep(name, header, stacked)

    def keep(self, name, header, stacked):
        """Keep the table `stacked` (columns, samples), s first, as `table` does."""
        if not numpy.logical_and.reduce(numpy.isfinite(stacked), axis=None):
            column, sample = numpy.argwhere(~numpy.isfinite(stacked))[0]
            raise SceneError(f"scene {self.scene.name}: {name}",
                             f"{header[column]} is not finite at s = {self.s[sample]:.9g} ({stacked[column, sample]})")
        self.tables[name] = (header, stacked)


def _vectors(*arrays):
    return [a for array in arrays for a in array]


def equilibrium(state):
    scene, fields = state.scene, state.fields
    dense = numpy.linspace(0.0, scene.length, max(scene.samples, 4001))
    residual = numpy.abs(fields.equilibrium_residual(dense))
    if not numpy.all(numpy.isfinite(residual)):
        at = dense[numpy.argmax(~numpy.isfinite(residual))]
        raise SceneError(f"scene {scene.name}: equilibrium", f"{fields.equilibrium_source} is not finite at s = {at:.9g}")
    # zero to rounding exactly where the residual lies inside the bound on its rounding: no scale of its own
    bound = fields.equilibrium_bound(dense)
    if numpy.any(residual > bound):
        state.verdict = NOT_EQUILIBRIUM
    worst = int(residual.argmax())
    state.values["equilibrium_residual_max"] = float(residual[worst])
    state.values["equilibrium_residual_at"] = float(dense[worst])
    state.values["equilibrium_rounding_bound"] = float(bound[worst])
    return f"max over {dense.size} points of {fields.equilibrium_source}, against its rounding bound", None, None


def curvature(state):
    state.values["curvature"] = state.fields.curvature(state.s)
    state.table("curvature", ["s", "curvature"], [state.s, state.values["curvature"]])
    return f"generated kernel ({state.scene.family})", 0.0, state.s.size


def torsion(state):
    state.values["torsion"] = state.fields.torsion(state.s)
    state.table("torsion", ["s", "torsion"], [state.s, state.values["torsion"]])
    return f"generated kernel ({state.scene.family})", 0.0, state.s.size


def turning_angle(state):
    shape = curve(state.scene, state.fields, state.s, state.decided)
    state.values["curve"] = shape
    return shape.method, None, shape.evaluations


def _theta(state):
    """The turning angle at the samples, evaluated when a quantity first asks for it."""
    if "theta" not in state.values:
        state.values["theta"] = state.values["curve"].angle_at(state.s)
    return state.values["theta"]


def _placement(state):
    """(rotation, offset) of the canonical curve: decided once per scene."""
    if "placement" not in state.decided:
        state.decided["placement"] = placement(state.scene, state.fields)
    return state.decided["placement"]


def frenet_frame(state):
    rotation, offset = _placement(state)
    frame = [rotation @ v for v in canonical_frame(_theta(state), state.fields.axis_angle)]
    state.values["frame"] = frame
    stacked = numpy.stack(frame)  # (vector, component, sample)
    gram = numpy.einsum("ack,bck->kab", stacked, stacked)
    orthonormality = float(numpy.max(numpy.abs(gram - numpy.eye(3))))
    state.table("frenet-frame", ["s"] + [f"{v}_{c}" for v in "tnb" for c in "xyz"], [state.s] + _vectors(*frame))
    return "closed form in the turning angle", orthonormality, None


def centerline(state):
    scene = state.scene
    rotation, offset = _placement(state)
    shape = state.values["curve"]
    stacked = numpy.empty((4, state.s.size))  # the table, written in place: s, then x
    stacked[0] = state.s
    points = shape.position_at(state.s, out=stacked[1:])
    if "placed as computed" not in state.decided:
        state.decided["placed as computed"] = numpy.array_equal(rotation, numpy.eye(3)) and not offset.any()
    if not state.decided["placed as computed"]:  # else x = I x + 0, exactly
        points[...] = rotation @ points + offset[:, None]
    state.values["centerline"] = points
    state.keep("centerline", ["s", "x", "y", "z"], stacked)
    error = abs(shape.error)
    if not error <= scene.tolerance:
        reason = f": {shape.note}" if shape.note else ""
        unit = f" {scene.units[0]}" if scene.units else ""  # a scene with [units]: its lengths are in its length unit
        state.warnings.append(f"centerline: tolerance {scene.tolerance:g}{unit} not met (error estimate {error:.3g}{unit}){reason}")
    elif not shape.converged:  # within the tolerance, but something was not decided (the note says what)
        unit = f" {scene.units[0]}" if scene.units else ""
        state.warnings.append(f"centerline: error estimate {error:.3g}{unit}, but {shape.note or 'not converged'}")
    return shape.method, error, shape.evaluations


def twist_density(state):
    scene, fields, s = state.scene, state.fields, state.s
    state.values["twist_density"] = kernels.twist_density(scene.twisting(s), scene.torsional_moment)
    state.values["twist_rate"] = kernels.twist_rate(scene.twisting(s), fields.torsion(s), scene.torsional_moment)
    state.table("twist-density", ["s", "k3", "xi_rate"], [s, state.values["twist_density"], state.values["twist_rate"]])
    return "generated kernels (k3), twist_rate", 0.0, s.size


def twist_angle(state):
    scene, fields = state.scene, state.fields
    rate = lambda x: kernels.twist_rate(scene.twisting(x), fields.torsion(x), scene.torsional_moment)[None, :]
    spikes = breakpoints(fields.bending, scene.length, unit=fields.unit) + breakpoints(scene.twisting, scene.length, unit=fields.unit)
    # xi is an angle: tolerance / L turns a point at distance L by the tolerance, in any units
    xi = antiderivative(rate, scene.length, scene.tolerance / scene.length, max_nodes=scene.max_nodes,
                        panel_length=PANEL_LENGTH * fields.unit, breakpoints=spikes)
    state.values["xi"] = xi(state.s)[0]
    if not xi.converged:
        state.warnings.append(f"twist-angle: tolerance {scene.tolerance / scene.length:g} (tolerance / L) not met (error estimate {xi.error:.3g}): {xi.note}")
    return "spectral (adaptive piecewise Chebyshev)", xi.error, xi.evaluations


def material_frame(state):
    tangent, normal, binormal = state.values["frame"]
    c, si = numpy.cos(state.values["xi"]), numpy.sin(state.values["xi"])
    directors = [c * normal + si * binormal, -si * normal + c * binormal, tangent]  # (def_xi)
    state.table("material-frame", ["s"] + [f"d{i}_{x}" for i in (1, 2, 3) for x in "xyz"], [state.s] + _vectors(*directors))
    return "(def_xi) from the Frenet frame and xi", None, None


def force(state):
    fields, s, B = state.fields, state.s, state.fields.bending
    kF, dkF, tau = fields.curvature(s), fields.curvature_d1(s), fields.torsion(s)
    components = [kernels.force_normal(B(s), B(s, 1), kF, dkF),
                  kernels.force_binormal(B(s), kF, tau, state.scene.torsional_moment), fields.tension(s)]
    state.table("force", ["s", "F_n", "F_b", "F_t"], [s, *components])
    state.values["force"] = components
    magnitude = numpy.linalg.norm(numpy.stack(components), axis=0)  # F' = 0: |F| is constant on any equilibrium
    state.values["force_max"] = float(numpy.max(magnitude))
    state.values["force_magnitude_spread"] = float(numpy.ptp(magnitude))
    return "generated kernels (F2)", None, s.size


def moment(state):
    tangent, _, binormal = state.values["frame"]
    vector = state.fields.bending(state.s) * state.values["curvature"] * binormal + state.scene.torsional_moment * tangent
    state.table("moment", ["s", "M_x", "M_y", "M_z"], [state.s, *vector])
    return "M = B k_F b + M3 t", None, None


def residual(state):
    fields, s, B, M3 = state.fields, state.s, state.fields.bending, state.scene.torsional_moment
    kF, dkF, ddkF = fields.curvature(s), fields.curvature_d1(s), fields.curvature_d2(s)
    tau, dtau = fields.torsion(s), fields.torsion_d1(s)
    residuals = [kernels.residual_dif_1(B(s), B(s, 1), kF, dkF, tau, dtau, M3),
                 kernels.residual_dif_2(B(s), B(s, 1), B(s, 2), kF, dkF, ddkF, tau, fields.tension(s), M3),
                 kernels.residual_dif_3(B(s), B(s, 1), kF, dkF, fields.tension_d1(s))]
    state.table("residual", ["s", "dif_1", "dif_2", "dif_3"], [s, *residuals])
    state.values["residual_max"] = float(max(numpy.max(numpy.abs(r)) for r in residuals))
    return "generated kernels (dif_1)-(dif_3)", None, s.size


def stiffness(state):
    s = state.s
    state.table("stiffness", ["s", "B", "kF"], [s, state.fields.bending(s), state.fields.curvature(s)])
    return "(inverse_stiffness) along the target curve", None, s.size


def stability(state):
    scene, fields = state.scene, state.fields
    if closes(scene):
        with one_blas_thread():
            return closed_rod_stability(state)
    if scene.family == "ring":
        turns = scene.length * scene.settings["curvature"] / (2 * math.pi)
        if round(turns) >= 1 and abs(turns - round(turns)) <= NEARLY_CLOSED * turns:
            state.warnings.append(f"stability: the ring is {turns:.12g} turns, not whole turns to 1e-9: it is tested as an "
                                  "open rod clamped at both ends, not as a closed ring (give the length or curvature "
                                  "of whole turns for the closed test)")
    try:
        found = critical_length(jacobi_matrix(scene, fields), scene.length, whole_rod="figure" in scene.want)
        if fields.refined is not None:  # a computed equilibrium: the critical length inherits its error
            inherit(found, critical_length(jacobi_matrix(scene, fields.refined()), scene.length), scene.length)
    except Refused as refused:
        raise _refusal(scene, refused) from None
    state.values["stability"] = found
    if found.root is not None and found.error > RELATIVE_TARGET * found.root:
        state.warnings.append(f"stability: relative accuracy {RELATIVE_TARGET:g} not met (error estimate {found.error:.3g})"
                              + (f": {found.note}" if found.note else ""))
    elif found.note:
        state.warnings.append(f"stability: {found.note}")
    if found.within_error:
        state.warnings.append(f"stability: {found.within_error}")
    return "clamped conjugate points of the Jacobi equations (jac_frenet): order-6 Magnus, pencil Newton", \
        found.error, found.evaluations


def _refusal(scene, refused):
    """The stability test's refusal as a scene error, naming the stiffness that varies fastest where the mesh gave out."""
    where, rates = f"scene {scene.path.name}: [rod] length = {scene.length:g}", {}
    for key, profile in (("bending", scene.bending), ("twisting", scene.twisting)):
        if refused.at is not None and isinstance(profile, Profile):
            at = numpy.array([refused.at])
            rates[key] = abs(float(profile(at, 1)[0] / profile(at)[0]))
    if rates and max(rates.values()) > 0:
        key = max(rates, key=rates.get)
        where = f"scene {scene.path.name}: [rod] {key} = {getattr(scene, key).text!r}"
    return SceneError(where, f"stability: {refused.reason}")


CLOSED_EQUILIBRIUM = 1e-9  # closure gap / L and F's spread / (<B> (2 pi / L)^2) at most this
NEARLY_CLOSED = 1e-2  # a ring within 1 % of whole turns that is not closed to 1e-9 is told which test it gets
CRITICAL_BOUND = 100.0  # critical_torsional_moment is looked for in (0, 100 <B> K]


def _constant_to_rounding(profile, length):
    """B equal to B(0) within their rounding bounds at 1024 points: a constant written as an expression in s."""
    x = numpy.linspace(0.0, length, 1024)
    values, bounds = profile(x), profile.rounding_bound(x)
    return bool(numpy.all(numpy.abs(values - values[0]) <= bounds + bounds[0]))


def ring_curvature(scene, fields):
    """K of a closed rod that stays an equilibrium at every M3 (a ring): the (ring) family, or a closed
    planar rod of constant B (k_F = c/B solves (dif_1) for M3 != 0 only when B' = 0); else None."""
    if scene.family == "ring":
        return scene.settings["curvature"]
    if scene.family == "planar" and scene.settings.get("closed") is True and degree(scene.bending.tree) == 0:
        return float(fields.curvature(numpy.array([0.0]))[0])
    return None


def closed_rod(scene, fields, moment=None):
    return closed_stability.ClosedRod(scene.length, fields.bending, scene.twisting, fields.curvature, fields.curvature_d1,
                                      fields.tension, scene.torsional_moment if moment is None else moment)


def _field_label(scene, field):
    """Where the scene gives a closed rod's field, and its value (for a refusal)."""
    if field == "torsional_moment":
        return f"[rod] torsional_moment = {scene.torsional_moment:g}"
    if field == "twisting":
        return f"[rod] twisting = {scene.twisting.text!r}"
    if scene.family == "ring":
        settings = scene.settings
        if field == "curvature":
            return f"[solution] curvature = {settings['curvature']:g}"
        source = getattr(scene.bending, "source", None)  # a constant [rod] bending turned into c0
        return (f"[rod] bending = {source!r}" if source is not None else
                "[solution] " + ", ".join(f"{k} = {settings[k]:g}" for k in ("a0", "b0", "c0") if k in settings))
    return f"[rod] bending = {scene.bending.text!r}"


def natural_closed_rod(scene, fields):
    """The closed rod in natural units (closed_stability.in_natural_units) and those units, refused naming its
    fields where float64 cannot decide its stability (closed_stability.representable): quickly, before the solve."""
    try:
        rod, units = closed_stability.in_natural_units(closed_rod(scene, fields))
        closed_stability.representable(rod)
    except closed_stability.NotRepresentable as refused:
        raise SceneError(f"scene {scene.name}: " + "; ".join(_field_label(scene, f) for f in refused.fields),
                         f"stability: {refused.reason}") from None
    return rod, units


def closed_equilibrium(scene, rod):
    """Refuse a closed scene that is not a closed equilibrium: its tangents must close and F be constant in space."""
    sampled = closed_stability.sample(rod, 4096)
    gap = float(numpy.linalg.norm(numpy.sum(sampled.frame[:, :, 2], axis=0) * sampled.weight)) / rod.length
    spread = float(numpy.max(numpy.linalg.norm(sampled.force - sampled.force.mean(axis=0), axis=1)))
    # relative to the larger of the force itself and the bending scale: a large M3 makes F large, and
    # its rounding with it
    spread /= max(sampled.scale, float(numpy.max(numpy.linalg.norm(sampled.force, axis=1))))
    if not (gap <= CLOSED_EQUILIBRIUM and spread <= CLOSED_EQUILIBRIUM):  # NaN (a field not finite somewhere) too
        raise SceneError(f"scene {scene.name}: [output] want",
                         f"'stability' of a closed rod needs a closed equilibrium: the closure gap |int t ds| / L is {gap:.3g} "
                         f"and the spread of F in space / max(|F|, <B> (2 pi / L)^2) is {spread:.3g} (both must be <= {CLOSED_EQUILIBRIUM:g})")
    return gap, spread


def _add_note(found, text):
    found.note = (found.note + "; " if found.note else "") + text


def monodromy_check(rod, found):
    """The monodromy count of the eigenvalues below -gap, against Rayleigh-Ritz's count there.

    The count cannot resolve eigenvalues closer to 0 than its contour's gap (D is a determinant with
    four zero modes at 0): those keep Rayleigh-Ritz's sign, decided by its error estimate, and a note
    names their margin. Returns (count, lower bound, distance from a whole winding, gap)."""
    gap = closed_stability.contour_gap(found.spectrum)
    try:
        count, low, distance, _ = closed_stability.count_below(rod, gap)
    except closed_stability.CountBudget as budget:
        _add_note(found, f"{budget}: the Rayleigh-Ritz verdict is not checked by a second method")
        return None, None, None, gap
    below = sum(value < -gap for value in found.spectrum)
    if count != below or distance > 1e-3:
        found.stable = None
        _add_note(found, f"the two methods disagree: {below} eigenvalues below {-gap:.3g} by Rayleigh-Ritz, "
                         f"{count} by the monodromy count")
    near = [value for value in found.spectrum if -gap <= value < -found.error]
    if near:
        margin = (f"{abs(max(near)) / found.error:.3g} times its error estimate {found.error:.3g} from 0" if found.error > 0
                  else "its error estimate is 0")
        _add_note(found, f"{len(near)} negative eigenvalue(s) from {min(near):.3g} to {max(near):.3g} lie closer to 0 than the "
                         f"monodromy count resolves ({gap:.3g}): their sign is Rayleigh-Ritz's alone, {margin}")
    return count, low, distance, gap


def twist_per_moment(scene, unit=1.0):
    """(int_0^L c ds / C) / (2 pi), its error, and c (the largest C on a grid): the ring's twist in turns per
    unit M3 times c (k3 = M3 / C on a ring, tau_F = 0; the rod's natural state is untwisted, so this twist
    is its excess twist). c keeps a C near float64's edges (1e-310) from overflowing 1 / C."""
    reference = float(numpy.max(scene.twisting(numpy.linspace(0.0, scene.length, 257))))
    inverse = lambda x: reference / scene.twisting(x)[None, :]
    size = scene.length * float(numpy.max(inverse(numpy.linspace(0.0, scene.length, 257))))
    integral = antiderivative(inverse, scene.length, 1e-13 * size, max_nodes=scene.max_nodes,
                              panel_length=scene.length / 8, breakpoints=breakpoints(scene.twisting, scene.length, unit=unit))
    value = float(integral(numpy.array([scene.length]))[0][0])
    return value / (2 * math.pi), (abs(integral.error) + 4 * EPSILON * abs(value)) / (2 * math.pi), reference


def closed_rod_stability(state):
    scene, fields = state.scene, state.fields
    rod, units = natural_closed_rod(scene, fields)
    gap_closure, spread = closed_equilibrium(scene, rod)
    try:
        found = closed_stability.spectral(rod)
    except closed_stability.NotRepresentable as refused:
        raise SceneError(f"scene {scene.name}: " + "; ".join(_field_label(scene, f) for f in refused.fields),
                         f"stability: {refused.reason}") from None
    count, low, distance, gap = monodromy_check(rod, found)
    values = {"closed": found, "closure_gap_relative": gap_closure, "force_spread_relative": spread,
              "monodromy_count": count, "lower_bound": low, "monodromy_gap": gap}
    K = ring_curvature(scene, fields)
    if K is None and scene.family == "planar" and _constant_to_rounding(scene.bending, scene.length):
        state.warnings.append("stability: no critical_torsional_moment: it is reported for a closed planar rod whose "
                              "bending is written as a constant (k_F = c/B is an equilibrium at every M3 only where "
                              "B' = 0; a constant written as an expression in s is not recognised as one)")
    if K is not None:
        # in natural units <B> K is K L / 2 pi (<B> is the stiffness unit: the mean on the same 1024 points)
        bound = units.moment(CRITICAL_BOUND * K * units.length)
        pencil = {"units": units}
        at = lambda m: dataclasses.replace(rod, torsional_moment=m)  # M3 in natural units
        critical, error, _ = closed_stability.critical_torsional_moment(at, CRITICAL_BOUND * K * units.length, pencil=pencil,
                                                                        unit=K * units.length)
        if critical is not None and not (numpy.isfinite(critical) and numpy.isfinite(error)):
            raise SceneError(f"scene {scene.name}: {_field_label(scene, 'torsional_moment')}",
                             f"stability: the critical torsional moment is {critical:g} +- {error:g} in float64")
        if critical is not None:  # back in the scene's units, with the two roundings of the conversion
            critical = units.moment(critical)
            error = units.moment(error) + 2 * float(numpy.spacing(abs(critical)))
        if critical == 0:  # unstable (or neutral) at M3 = 0 already: there is no threshold to lose
            critical, error = None, None
            state.warnings.append("stability: the ring is unstable (or neutral) already at M3 = 0 (e.g. more than one turn, or C / B near 0, neutral to rounding): "
                                  "critical_torsional_moment is null, there is no threshold")
        values.update(critical=critical, critical_error=error, critical_bound=bound, pencil=pencil)
        values.update(twist_per_moment=twist_per_moment(scene, fields.unit))
        excess = _excess_twist(values, scene.torsional_moment)
        if not all(numpy.isfinite(v) for v in excess.values() if v is not None):
            raise SceneError(f"scene {scene.name}: {_field_label(scene, 'torsional_moment')}; {_field_label(scene, 'twisting')}",
                             f"stability: the excess twist M3 int ds / C / (2 pi) overflows float64 ({excess})")
    state.values["closed_stability"] = values
    if found.note:
        state.warnings.append(f"stability: {found.note}")
    return ("closed rod: Rayleigh-Ritz on Frenet-frame Fourier modes (closed_density_matrix), closure and zero modes "
            "removed; checked by the monodromy count (argument principle)"), found.error, found.modes


RING_FIGURE_POINTS = 61  # M3 values on the eigenvalue curves
RING_FIGURE_REACH = 1.3  # the curves run over [0, 1.3 x the critical M3] (Michell's value when none is found)
RING_FIGURE_PAST = 1.15  # the unstable mode is drawn at 1.15 x the critical M3 (at the scene's M3 if past it)


def closed_ring_figure(state):
    """The ring's stability figure (figures.closed_ring_png): eigenvalues against M3 and the lowest mode."""
    from .output.figures import closed_ring_png

    scene, fields, values = state.scene, state.fields, state.values["closed_stability"]
    michell = math.sqrt(3) * values["pencil"]["units"].stiffness * ring_curvature(scene, fields)
    critical = values["critical"]
    reference = critical if critical else michell
    moments = numpy.linspace(0.0, RING_FIGURE_REACH * reference, RING_FIGURE_POINTS)
    units = values["pencil"]["units"]
    curves = closed_stability.eigenvalue_curves(values["pencil"], moments / units.stiffness * units.length)
    shown = scene.torsional_moment if scene.torsional_moment > reference else RING_FIGURE_PAST * reference
    rod, _ = closed_stability.in_natural_units(closed_rod(scene, fields, shown))
    _, points, displacement = closed_stability.lowest_mode(rod, values["pencil"]["modes"])
    points = points * units.length
    return closed_ring_png(scene, moments, curves, michell, critical, shown, points, displacement)


def figure(state):
    try:
        from .output.figures import figure_png, stability_png
    except ImportError as error:
        raise SceneError(f"scene {state.scene.name}: [output] want",
                         f"'figure' needs matplotlib ({error.name} is missing): pip install -e '.[figures]'") from None
    if "stability" in state.values:
        state.values["stability_figure"] = stability_png(state.scene, state.values["stability"])
    if "critical" in state.values.get("closed_stability", {}):
        state.values["stability_figure"] = closed_ring_figure(state)
    points = state.values["centerline"]
    if state.scene.family == "design":
        from .output.figures import design_png

        state.values["figure"] = design_png(state.scene, state.s, points.T, state.values["curvature"],
                                            state.fields.bending(state.s))
        return "matplotlib", None, None
    axis = None
    if state.scene.family in ("generalized-helix", "circular-helix", "lancret"):
        rotation, offset = _placement(state)
        axis = (offset, rotation[:, 2])  # the canonical axis is the z axis through the origin
    state.values["figure"] = figure_png(state.scene, state.s, points.T, state.values["curvature"], axis)
    return "matplotlib", None, None


QUANTITIES = {"equilibrium": equilibrium, "curvature": curvature, "torsion": torsion, "turning-angle": turning_angle,
              "frenet-frame": frenet_frame, "centerline": centerline, "twist-density": twist_density,
              "twist-angle": twist_angle, "material-frame": material_frame, "force": force, "moment": moment,
              "residual": residual, "stiffness": stiffness, "stability": stability, "figure": figure}
assert set(QUANTITIES) == set(GRAPH)


def ring_profile(scene):
    """B of (ring) as a profile, so that its positivity is proved like any other."""
    settings = scene.settings
    K = settings["curvature"]
    a0, b0, c0 = settings.get("a0", 0.0), settings.get("b0", 0.0), settings.get("c0", K * K)
    _ring_constants_in_float64(scene, K, c0)
    text = f"{a0!r}*cos({K!r}*s) + {b0!r}*sin({K!r}*s) + {c0!r}/{K!r}**2"
    where = f"scene {scene.path.name}: [solution] (ring stiffness)"
    return Profile(parse(text, {}, where), text, where)


def _ring_constants_in_float64(scene, K, c0):
    """Refuse, naming curvature and its value, a ring whose c0 / K^2 (ring) or K L is beyond float64."""
    where = f"scene {scene.path.name}: [solution] curvature = {K:g}"
    stiffness = c0 / K / K if K != 0 else math.inf
    if not math.isfinite(stiffness) or (stiffness == 0 and c0 != 0):
        what = "overflows" if stiffness else "underflows to 0"
        raise SceneError(where, f"the ring's stiffness c0 / K^2 = {c0:g} / ({K:g})^2 {what} in float64: "
                                "choose units nearer the rod's scale")
    square = K * K  # (ring) is written and evaluated with K^2 itself
    if not (math.isfinite(square) and square >= numpy.finfo(float).tiny):
        what = "overflows" if square else "underflows"
        raise SceneError(where, f"the ring's K^2 = ({K:g})^2 {what} float64's normal range (its stiffness is "
                                f"c0 / K^2): choose units nearer the rod's scale")
    if not math.isfinite(K * scene.length):
        raise SceneError(where, f"the ring's turning K L = {K:g} x {scene.length:g} overflows float64: "
                                "choose units nearer the rod's scale")


def validate(scene):
    """Refuse before any work what the run would refuse; returns (the plan, the family's fields)."""
    quantities = plan(scene)
    label = f"scene {scene.path.name}"
    columns = sum(len(_COLUMNS.get(q, ())) for q in quantities)
    if scene.samples * max(columns, 1) > MAX_SAMPLE_VALUES:
        raise SceneError(f"{label}: [output] samples", f"{scene.samples} samples x {columns} columns exceed the memory budget "
                                                       f"of {MAX_SAMPLE_VALUES:.0e} values")
    # B is proved positive and smooth enough here; a family that brings its own B proves it in family_fields
    bending = ring_profile(scene) if scene.family == "ring" else None if scene.family in ("lancret", "design") else scene.bending
    if bending is not None:
        bending.check_positive(scene.length)
    for quantity in quantities:
        for item in GRAPH[quantity][1]:
            if item == "C":
                scene.twisting.check_positive(scene.length)
            elif item != "B" and bending is not None:
                bending.check_finite(scene.length, item.count("'"), purpose=quantity)
    found = None if scale_from_scene(scene) else family_fields(scene)  # cheap fields carry the unit: build them once
    check_first_mesh(scene, quantities, label, None if found is None else found.unit)
    return quantities, found if found is not None else family_fields(scene)


def check_first_mesh(scene, quantities, label, unit=None):
    """Refuse a scene whose integrals' first mesh (one panel per PANEL_LENGTH length units u) is above
    the node budget: a curve that turns too often for it, in any units."""
    integrates = ("twist-angle" in quantities or scene.settings.get("closed") is True
                  or ("turning-angle" in quantities and rate_kind(scene)[0] == "general"))
    if not integrates:
        return
    panel = PANEL_LENGTH * (length_unit(scene) if unit is None else unit)
    first_mesh = math.ceil(scene.length / panel) * DEGREE
    if first_mesh > scene.max_nodes:
        raise SceneError(f"{label}: [rod] length", f"{scene.length:g} needs {first_mesh} nodes for the first mesh of its "
                                                   f"integrals (panels of {panel:g}, {PANEL_LENGTH:g} length units set by its "
                                                   f"largest turning rate), above the node budget [output] max_nodes = {scene.max_nodes}")


_COLUMNS = {"stiffness": "Bk", "curvature": "k", "torsion": "t", "frenet-frame": "t" * 9, "centerline": "xyz", "twist-density": "kx",
            "material-frame": "d" * 9, "force": "ntb", "moment": "xyz", "residual": "123"}


@dataclasses.dataclass
class Result:
    """What `compute` returns: the samples `s`, `result[name]` for every computed table, `summary`."""
    s: numpy.ndarray
    tables: dict
    summary: dict
    figure: bytes = None
    stability_figure: bytes = None  # the singularity measure against s, with "stability" and "figure"
    stability: object = None  # open rods: solvers.stability.Stability; closed rods: solvers.closed_stability.ClosedStability

    def __getitem__(self, name):
        """The table `name` without its s column: (n,) for one column, else (n, columns); "figure" the PNG
        bytes, "stability" the clamped test's result (`.critical_length`, `.error`, `.conjugate_points`) or, for a
        closed rod, the constrained second variation's (`.stable`, `.index`, `.eigenvalues`)."""
        if name in self._others():
            return self._others()[name]
        if name not in self.tables and isinstance(name, str) and name in self.summary:
            raise KeyError(f"{name!r} is a number of the summary, not a table: result.summary[{name!r}] = {self.summary[name]!r}")
        if name not in self.tables:
            available = ", ".join(list(self.tables) + list(self._others()))
            hint = nearest(str(name), WANTS) if name not in WANTS else ""
            raise KeyError(f"{name!r} was not computed{hint}; computed: {available or 'nothing'}")
        columns = self.tables[name][1][1:]
        return columns[0].copy() if len(columns) == 1 else columns.T.copy()

    def __contains__(self, name):
        return name in self.tables or name in self._others()

    def _others(self):
        """What is not a table: the figure and the stability result, when computed."""
        return {name: value for name, value in (("figure", self.figure), ("stability", self.stability)) if value is not None}


def with_want(scene, want):
    """A copy of the scene asking for `want` instead."""
    want = [want] if isinstance(want, str) else list(want)
    for item in want:
        if item not in WANTS:
            raise SceneError(f"scene {scene.path.name}: want", f"unknown quantity {item!r}{nearest(str(item), WANTS)}; "
                                                               f"any of: {', '.join(WANTS)}")
    if not want:
        raise SceneError(f"scene {scene.path.name}: want", "asks for nothing")
    scene = dataclasses.replace(scene, want=tuple(dict.fromkeys(want)))
    check_wants(scene, f"scene {scene.path.name}")
    return scene


@dataclasses.dataclass
class Prepared:
    """What stays the same from call to call on one scene: its plan, fields, samples and `decided`,
    the dict where quantities keep what they decide once (the mesh, where B dips, the placement)."""
    quantities: list
    fields: object
    samples: numpy.ndarray
    decided: dict


_PREPARED = weakref.WeakKeyDictionary()  # scene -> {want: (scene asking for it, Prepared)}


def prepare(scene, want=None):
    """(the scene asking for `want`, its Prepared): validated once per scene and want, then kept."""
    if not isinstance(scene, Scene):
        raise TypeError(f"compute wants a Scene (from rods.load or rods.loads) or a scene file's path, "
                        f"got {type(scene).__name__}")
    key = None if want is None else ((want,) if isinstance(want, str) else tuple(want))
    kept = _PREPARED.get(scene)
    if kept is None:
        kept = _PREPARED[scene] = {}
    if key in kept:
        return kept[key]
    asked = check(scene)  # however the scene was made (loads, load, dataclasses.replace)
    asked = asked if want is None else with_want(asked, want)
    quantities, fields = validate(asked)
    samples = numpy.linspace(0.0, asked.length, asked.samples)
    samples.flags.writeable = False
    prepared = Prepared(quantities, fields, samples, {})
    if fields.curve is None:  # a family that integrates in its fields (elastica, design) does so on every call
        kept[key] = asked, prepared
    return asked, prepared


def compute(scene, want=None):
    """Compute the scene's plan in memory (want: override the scene's [output] want).

    The first call on a scene validates it and decides what stays the same (see Prepared); later
    calls on the same scene object compute on those decisions.
    """
    started = time.perf_counter()
    scene, prepared = prepare(scene, want)
    quantities = prepared.quantities
    state = State(scene, prepared)
    for quantity in quantities:
        tick = time.perf_counter()
        try:
            method, error, evaluations = QUANTITIES[quantity](state)
        except numpy.linalg.LinAlgError as failed:  # LAPACK on numbers at float64's edge (B or C near 1e-320, M3 near 1e308)
            raise SceneError(f"scene {scene.name}: {quantity}",
                             f"the linear algebra failed ({failed}): B, C or M3 are too far from one another or from 1 "
                             "for float64; write the scene in units nearer the rod's own scale") from None
        state.record(quantity, method, tick, error, evaluations)
        if state.verdict == NOT_EQUILIBRIUM:
            break
    if "centerline" in state.computed:
        state.computed["centerline"]["seconds"] = round(state.computed["centerline"]["seconds"]
                                                        + state.computed["turning-angle"]["seconds"], 6)
        if state.values["curve"].floor is not None:  # part of the estimate: no float64 computation gets below it
            state.computed["centerline"]["conditioning_floor"] = state.values["curve"].floor
    wanted = {name: table for name, table in state.tables.items() if name in scene.want}
    summary = _summary(state, quantities, time.perf_counter() - started)
    return Result(state.s, wanted, summary, state.values.get("figure"), state.values.get("stability_figure"),
                  state.values.get("stability", state.values.get("closed_stability", {}).get("closed")))


def _closed_summary(values, moment):
    found = values["closed"]
    out = {
        "closed_stable": found.stable,
        "constrained_index": found.index if found.index_settled else None,
        "constrained_index_at_least": found.index,
        "constrained_index_by_monodromy": values["monodromy_count"],
        "monodromy_counts_below": -values["monodromy_gap"],
        "lowest_eigenvalues": found.eigenvalues,
        "lowest_eigenvalues_error": found.error,
        "eigenvalue_normalisation": "lambda of int z^T H z ds = lambda int |w|^2 ds, divided by (2 pi / L)^2 <B> "
                                    "(for a homogeneous ring of one turn: lambda R^2 / B)",
        "eigenvalue_lower_bound": values["lower_bound"],
        "zero_modes": list(closed_stability.ZERO_MODES),
        "zero_mode_residual": found.zero_mode_residual,
        "fourier_modes": found.modes,
        "closure_gap_relative": values["closure_gap_relative"],
        "force_spread_relative": values["force_spread_relative"],
    }
    if "critical" in values:
        out["critical_torsional_moment"] = values["critical"]
        out["critical_torsional_moment_error"] = values["critical_error"]
        out["critical_torsional_moment_bound"] = values["critical_bound"]
        out.update(_excess_twist(values, moment))
    return out


def _excess_twist(values, moment):
    """The ring's excess twist M3 int ds / C / (2 pi) in turns, now and at critical_torsional_moment."""
    per_moment, per_moment_error, reference = values["twist_per_moment"]  # turns per unit M3, times reference
    out = {"excess_twist_turns": moment / reference * per_moment}
    critical = values["critical"]
    if critical is None:
        return dict(out, critical_excess_twist_turns=None, critical_excess_twist_turns_error=None)
    turns = critical / reference * per_moment
    out["critical_excess_twist_turns"] = turns
    out["critical_excess_twist_turns_error"] = float(values["critical_error"] / reference * per_moment
                                                     + critical / reference * per_moment_error + EPSILON * turns)
    return out


def _summary(state, quantities, seconds):
    scene, fields, values = state.scene, state.fields, state.values
    if "summary" not in state.decided:  # the scene's name and constants: the same on every call
        state.decided["summary"] = scene.name, {k: float(v) for k, v in fields.constants.items()}
    name, constants = state.decided["summary"]
    summary = {
        "scene": name, "family": scene.family, "verdict": state.verdict, "expected": scene.expect,
        "length": scene.length, "samples": scene.samples, "tolerance": scene.tolerance,
        "constants": dict(constants),
        "axis_angle": fields.axis_angle, "initial_radius": fields.initial_radius,
        "computed": state.computed, "warnings": state.warnings,
        "seconds": round(seconds, 6),
    }
    if scene.family in ("generalized-helix", "circular-helix", "lancret") and "placement" in state.decided:
        if "helix axis" not in state.decided:
            rotation, offset = state.decided["placement"]
            state.decided["helix axis"] = [float(x) for x in offset], [float(x) for x in rotation[:, 2]]
        point, direction = state.decided["helix axis"]
        summary["helix_axis"] = {"point": list(point), "direction": list(direction)}
    if scene.settings.get("closed") is True and "centerline" in values:
        points = values["centerline"]
        summary["closure_gap"] = float(numpy.linalg.norm(points[:, -1] - points[:, 0]))
        theta = _theta(state)
        summary["total_turning"] = float(theta[-1] - theta[0])
    if fields.admissible is not None:
        summary["admissible_interval"] = fields.admissible
    if "closed_stability" in values:
        summary.update(_closed_summary(values["closed_stability"], scene.torsional_moment))
    if "stability" in values:
        found = values["stability"]
        summary["critical_length"] = None if found.critical_length is None else float(found.critical_length)
        summary["critical_length_error"] = float(found.error)
        summary["clamped_stable"] = found.critical_length is None
        if found.measure is not None:
            summary["conjugate_points"] = [float(r) for r in found.conjugate_points]
    for key in ("equilibrium_residual_max", "equilibrium_residual_at", "equilibrium_rounding_bound", "force_max", "force_magnitude_spread", "residual_max"):
        if key in values:
            summary[key] = values[key]
    if state.verdict == NOT_EQUILIBRIUM:
        summary["not_computed"] = [q for q in quantities if q not in state.computed]
        summary["note"] = (f"not an equilibrium: {fields.equilibrium_source} reaches {values['equilibrium_residual_max']:.6g} "
                           f"at s = {values['equilibrium_residual_at']:.6g}; nothing else was computed")
    if scene.units is not None:
        summary["units"] = scene_units.reported(scene.units, summary)
    return summary
