"""Centerlines from the turning angle: theta(s) = int theta', tangent t(theta), x = int t.

The frame of a Lancret helix with axis z is t = (-sin a sin theta, sin a cos theta, cos a),
n = (-cos theta, -sin theta, 0), b = t x n (planar curves: a = pi/2). Closed forms are used where
the turning rate allows them (constant rate; rate A / B with B linear); otherwise both integrals
are adaptive piecewise-Chebyshev antiderivatives.
"""
import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Callable

import numpy

from ..scene.expressions import linear_coefficients
from ..scene.errors import SceneError
from ..scene.features import breakpoints
from ..scene.variation import hidden_effect
from ..scene.vectors import unit
from .spectral import (DEGREE, bare_mesh, EPS, LONG_EPS, MAX_NODES, MESH_SAMPLES, TWO_PI, Mesh, antiderivative, aligned, antiderivative_at, at_fractions, at_samples,
                       fraction_values, integrate, mesh, node_integration, nodes, product)

FIRST_PANEL = 32.0  # length of the panels the mesh decision starts from, in length units (then bisected where needed)
MEASURED_SAMPLES = 4096  # at most this many samples (and three points inside every panel) measure the error


@dataclass
class Curve:
    angle: Callable  # theta(s)
    position: Callable  # canonical x(s), shape (3, n)
    method: str
    error: float
    evaluations: int
    converged: bool = True
    note: str = ""
    samples: numpy.ndarray = None  # where `on_samples` evaluates faster than angle and position do
    on_samples: Callable = None  # ("angle" | "position", out) -> theta (n,) | canonical x (3, n) at the samples
    floor: float = None  # the conditioning floor included in `error`, where it was computed

    def angle_at(self, s):
        return self.on_samples("angle", None) if self.on_samples is not None and s is self.samples else self.angle(s)

    def position_at(self, s, out=None):
        """The canonical x at s (3, n), written into `out` if given."""
        if self.on_samples is not None and s is self.samples:
            return self.on_samples("position", out)
        if out is None:
            return self.position(s)
        out[...] = self.position(s)
        return out


PLANAR = math.pi / 2  # the axis angle of a planar curve, as the families set it


def axis_cosine(alpha):
    """cos(alpha), and exactly 0 for a planar curve (z = 0, not cos(fl(pi / 2)) s)."""
    return 0.0 if alpha == PLANAR else math.cos(alpha)


def _real(s):
    """s as a float64 array, or as it is in extended precision (numpy.longdouble)."""
    return s if getattr(s, "dtype", None) == numpy.longdouble else numpy.asarray(s, dtype=float)


def canonical_frame(theta, alpha):
    """t, n, b (each shape (3, n)) for turning angles theta and axis angle alpha."""
    sa, ca = math.sin(alpha), axis_cosine(alpha)
    tangent = canonical_tangent(theta, alpha)
    normal = numpy.stack([-numpy.cos(theta), -numpy.sin(theta), numpy.zeros_like(theta)])
    binormal = numpy.stack([ca * numpy.sin(theta), -ca * numpy.cos(theta), numpy.full_like(theta, sa)])
    return tangent, normal, binormal


def canonical_tangent(theta, alpha):
    """t alone (shape (3,) + theta.shape): what the position integral needs."""
    sa = math.sin(alpha)
    return numpy.stack([-sa * numpy.sin(theta), sa * numpy.cos(theta), numpy.full_like(theta, axis_cosine(alpha))])


def rate_kind(scene):
    if scene.family in ("ring", "circular-helix"):
        return "constant", None
    if scene.family in ("planar", "generalized-helix"):
        line = linear_coefficients(scene.bending)
        if line is not None:
            return ("constant", None) if line[1] == 0 else ("linear", line)
    return "general", None


def curve(scene, fields, samples=None, decided=None):
    """The turning angle and canonical centerline of the scene, with method and error estimate.

    `decided`: a dict kept between calls on the same scene, where what does not change from call to
    call (is B linear, where it dips, the mesh, the error of a closed form) is decided once.
    """
    if fields.curve is not None:  # the family integrated them itself (elastica, design)
        return fields.curve
    decided = {} if decided is None else decided
    alpha, x0, length = fields.axis_angle, fields.initial_radius, scene.length
    if "rate" not in decided:
        decided["rate"] = rate_kind(scene)
    kind, line = decided["rate"]
    if kind == "general":
        try:
            breaks = () if "curve" in decided else breakpoints(fields.bending, length, unit=fields.unit)
            found = spectral_curve(fields.turning_rate, alpha, x0, length, scene.tolerance, scene.max_nodes, breaks,
                                   samples, decided, fields.unit)
            return with_hidden(found, scene, fields)
        except FloatingPointError as error:
            raise SceneError(f"scene {scene.path.name}: centerline", str(error)) from None
    rate = float(fields.turning_rate(numpy.array([0.0]))[0])
    closed = constant_rate(rate, alpha, x0, length) if kind == "constant" else linear_stiffness(rate, line, alpha, x0, length)
    angle, position, turning, reach, method = closed
    if "closed form" not in decided:
        samples = numpy.array([0.0, length]) if samples is None else samples
        floor = EPS * (reach * (turning + 1) / 2 + abs(x0) + (0.0 if alpha == PLANAR else length * abs(alpha) / 2))  # as conditioning_floor
        decided["closed form"] = closed_form_error(position, samples, turning, reach, x0) + floor, floor
    error, floor = decided["closed form"]
    return Curve(angle, position, method, error, 1, floor=floor)


def with_hidden(found, scene, fields):
    """The curve with its estimate raised by what B can hide from its samples (variation.hidden_effect): with
    theta' = strength / B (planar, generalized-helix), theta moves by at most |strength| times the effect and
    x by L times that; where the enclosures' budget ended, not converged, the note naming what was not excluded."""
    if scene.family not in ("planar", "generalized-helix"):
        return found
    effect, unresolved = hidden_effect(fields.bending, scene.length, fields.unit)
    if not effect and unresolved is None:
        return found
    strength = abs(float(fields.turning_rate(numpy.array([0.0]))[0]) * float(fields.bending(numpy.array([0.0]))[0]))
    bound = strength * effect * scene.length * (1 + 2.0 ** -40)  # x(0) is exact: only the integral of t(theta) moves
    if unresolved is None:
        return dataclasses.replace(found, error=found.error + bound)
    where, width, share = unresolved
    note = (f"{fields.bending.symbol} is not resolved by its enclosures near s = {where:.9g} (pieces of {width:.3g}): a deviation "
            f"of up to {share:.3g} of {fields.bending.symbol} narrower than the scan's fine spacing is not excluded there; "
            f"the estimate includes its effect, at most {bound:.3g}")
    return dataclasses.replace(found, error=found.error + bound, converged=False, note="; ".join(filter(None, [found.note, note])))


def constant_rate(rate, alpha, x0, length):
    """theta = rate s: (angle, position, total turning, max |dx/dtheta|, method)."""
    sa, ca = math.sin(alpha), axis_cosine(alpha)
    angle = lambda s: rate * _real(s)

    def position(s):
        s = _real(s)
        return numpy.stack([x0 - sa * (1 - numpy.cos(rate * s)) / rate, sa * numpy.sin(rate * s) / rate, ca * s])
    return angle, position, abs(rate) * length, sa / abs(rate) if rate else 0.0, "closed form (constant turning rate)"


def linear_stiffness(rate, line, alpha, x0, length):
    """theta' = strength / B with B = b0 + b1 s: theta = a log(1 + b1 s / b0), a = strength / b1."""
    sa, ca = math.sin(alpha), axis_cosine(alpha)
    b0, b1 = line
    strength = rate * b0
    a = strength / b1
    angle = lambda s: a * numpy.log1p(b1 * _real(s) / b0)

    def position(s):
        s = _real(s)
        u, theta = 1 + b1 * s / b0, angle(s)
        scale = b0 / b1 / (1 + a * a)
        sine_integral = scale * (u * (numpy.sin(theta) - a * numpy.cos(theta)) + a)
        cosine_integral = scale * (u * (numpy.cos(theta) + a * numpy.sin(theta)) - 1)
        return numpy.stack([x0 - sa * sine_integral, sa * cosine_integral, ca * s])
    reach = sa * max(b0, b0 + b1 * length) / abs(strength)
    return angle, position, abs(float(angle(length))), reach, "closed form (B linear: logarithmic turning angle)"


def closed_form_error(position, samples, turning, reach, x0):
    """Rounding of a closed-form centerline at the samples: measured against the same formulas in
    extended precision where there is one, else modelled (theta to eps relative moves x by eps
    turning reach; the sines, cosines and sums round to eps reach each; x0 to eps |x0|)."""
    if LONG_EPS <= EPS / 100:
        extended = position(numpy.asarray(samples, dtype=numpy.longdouble))
        if extended.dtype == numpy.longdouble:
            return float(numpy.abs(position(samples) - extended).max()) + LONG_EPS * (turning * reach + abs(x0))
    return EPS * (turning * reach + 2 * reach + abs(x0))


def _position_integrand(angle, alpha):
    return lambda s: canonical_tangent(angle(s), alpha)


@dataclass(frozen=True)
class CurveMesh:
    """What the adaptive integrals decide once per scene: the mesh, and the error of the centerline on it."""
    grid: Mesh
    error: float
    note: str
    evaluations: int  # spent deciding (once)
    estimate: str  # how the error was estimated
    floor: float  # the conditioning floor, included in `error`
    axial: numpy.ndarray  # z = cos(alpha) s at the samples
    measured: tuple = None  # on_mesh's float64 (values, offsets) on the grid, as measured: for the deciding call alone

    @cached_property  # read on every call
    def method(self):
        return f"spectral (piecewise Chebyshev on {self.grid.panels} panels, turning angle then position)"


def on_mesh(grid, turning_rate, alpha, x0):
    """theta and the canonical x, y on a fixed mesh, in the mesh's precision: (values of theta', t_x,
    t_y at the points (3, panels, degree), their antiderivatives at the panels' left ends (3, panels))."""
    sa = math.sin(alpha)
    rates = turning_rate(grid.points)
    values = numpy.empty((3, grid.panels, grid.degree), dtype=rates.dtype)
    values[0] = rates.reshape(grid.panels, grid.degree)
    theta, theta_offsets, _ = integrate(grid, values[:1], (0.0,), angle=True)  # modulo 2 pi
    numpy.sin(theta[0], out=values[1])
    values[1] *= -sa
    numpy.cos(theta[0], out=values[2])
    values[2] *= sa
    _, x_offsets, _ = integrate(grid, values[1:], (x0, 0.0), points=False)
    offsets = numpy.empty((3, grid.panels), dtype=values.dtype)
    offsets[0], offsets[1:] = theta_offsets[0], x_offsets
    return values, offsets


def _sampled_curve(grid, values, offsets, alpha, method, decision, samples, spent):
    """The Curve from the values on the mesh: theta and x at the samples now, anywhere else on demand.
    `spent`: rate evaluations of the mesh decision, if this call made it."""
    ca = axis_cosine(alpha)

    def anywhere(s):
        s = numpy.asarray(s, dtype=float)
        return antiderivative_at(grid, values, offsets, s).reshape((3,) + s.shape), s

    def angle(s):
        return anywhere(s)[0][0]

    def position(s):
        found, s = anywhere(s)
        return numpy.stack([found[1], found[2], ca * s])

    def on_samples(what, out):
        if what == "angle":
            return at_samples(grid, values[:1], offsets[:1])[0]
        out = numpy.empty((3, samples.size)) if out is None else out
        at_samples(grid, values[1:], offsets[1:], out[:2])
        out[2] = decision.axial
        return out

    return Curve(angle, position, method, decision.error, spent + values.size // 3,
                 not decision.note, decision.note, samples, on_samples, decision.floor)


def spectral_curve(turning_rate, alpha, x0, length, tolerance, max_nodes=MAX_NODES, breaks=(), samples=None,
                   decided=None, unit=1.0):
    """Spectral centerline: the mesh is decided once (`decide_mesh`, kept in the dict `decided`), then
    theta and x are integrated on it with nothing re-decided.

    `breaks`: initial panel edges where the rate spikes (see features.breakpoints); `unit`: the scene's
    length unit, in which the first panels are set (families.length_unit).
    """
    samples = numpy.array([0.0, length]) if samples is None else samples
    decision, spent = None if decided is None else decided.get("curve"), 0
    if decision is None:
        decision = decide_mesh(turning_rate, alpha, x0, length, tolerance, max_nodes, breaks, samples, unit)
        spent = decision.evaluations
        if decided is not None:
            decided["curve"] = dataclasses.replace(decision, measured=None)  # later calls integrate again
    values, offsets = decision.measured if spent and decision.measured else on_mesh(decision.grid, turning_rate, alpha, x0)
    return _sampled_curve(decision.grid, values, offsets, alpha, decision.method, decision, samples, spent)


def decide_mesh(turning_rate, alpha, x0, length, tolerance, max_nodes, breaks, samples, unit=1.0):
    """The mesh, with the error of the float64 centerline on it: equal panels where B has no
    feature (`equal_mesh`), else adaptive for theta (to tolerance / (2 L)), then for x (to
    tolerance / 2), joined and graded where B dips or bumps (`adaptive_mesh`)."""
    if not len(breaks) and LONG_EPS <= EPS / 100:
        found = equal_mesh(turning_rate, alpha, x0, length, tolerance, max_nodes, samples, unit)
        if found is not None:
            return found
    return adaptive_mesh(turning_rate, alpha, x0, length, tolerance, max_nodes, breaks, samples, unit)


def axial_rounding(alpha, samples):
    """What rounding moves z = cos(alpha) s by: cos(alpha) to one ulp (exact at alpha = 0), the
    product to half of one (exact when cos(alpha) is +-1); a planar curve's z is exactly 0."""
    ca = axis_cosine(alpha)
    if not ca or not len(samples) or alpha == 0:
        return 0.0
    return (1.0 if abs(ca) == 1 else 1.5) * EPS * abs(ca) * float(numpy.abs(samples).max())


def with_floor(error, grid, turning_rate, alpha, x0, samples, floor=None):
    """(the estimate, the conditioning floor): the error measured or modelled on the grid, plus the
    floor (no float64 computation gets below it; `floor` if it is already known for these panels)
    and the rounding of z."""
    floor = conditioning_floor(grid, turning_rate, alpha, x0) if floor is None else floor
    error += floor
    error += axial_rounding(alpha, samples)
    return error, floor


def _decision(grid, error, floor, how, tolerance, alpha, samples, evaluations, exhausted="", measured=None):
    """The CurveMesh, with a note where the tolerance is not met."""
    if exhausted:
        note = exhausted
    elif error > tolerance:
        below = f"; the tolerance is below the conditioning floor {floor:.2g}" if tolerance < floor else ""
        note = (f"error estimate {error:.3g} above the tolerance {tolerance:g} on {grid.panels} panels "
                f"(estimated by {how}){below}")
    else:
        note = ""
    return CurveMesh(grid, error, note, evaluations, how, floor, axis_cosine(alpha) * samples, measured)


MEASURED = "float64 against extended precision"
EQUAL_TRIES = 3  # equal meshes measured (each twice as fine as the last) before the adaptive one
FEW_FRACTIONS = 64  # up to this many panels times panels, the mesh search compares by fractions alone


def equal_mesh(turning_rate, alpha, x0, length, tolerance, max_nodes, samples, unit=1.0):
    """The fewest equal panels whose x differs from x on a finer equal mesh by well within the
    tolerance (float64 comparisons, no extended precision), rounded up to a count that divides the
    samples evenly where one is near (shared sample maps, see spectral.aligned); then its error
    measured once (`extended_error`). None when no such mesh is found within the node budget."""
    first = max(1, math.ceil(length / (FIRST_PANEL * unit)))
    found, spent = {}, [0]

    def x_on(panels, points):
        """x at `points` equally spaced points of each of `panels` equal panels (from each left end)."""
        if panels not in found:
            grid = bare_mesh(numpy.linspace(0.0, length, panels + 1))
            found[panels] = grid, on_mesh(grid, turning_rate, alpha, x0)
            spent[0] += grid.points.size
        grid, (values, offsets) = found[panels]
        return at_fractions(grid.half, values[1:], offsets[1:], range(points), points)

    def difference(coarse, fine):
        """max |x on `coarse` panels - x on `fine` panels| at 8 points of every coarse panel: a guide to
        the truncation; what the chosen mesh vouches for is measured at every sample."""
        ours = x_on(coarse, 8)
        if fine % coarse == 0:  # the same points are fractions of the fine panels: one product
            reference = x_on(fine, 8).reshape(2, -1)[:, ::fine // coarse].reshape(2, coarse, 8)
        elif fine * coarse <= FEW_FRACTIONS:  # few panels: every fine panel at every k / (8 coarse), then the points picked
            panel, numerator = numpy.divmod(numpy.arange(8 * coarse) * fine, 8 * coarse)
            reference = x_on(fine, 8 * coarse)[:, panel, numerator].reshape(2, coarse, 8)
        else:
            grid, (values, offsets) = found[fine]
            at = (numpy.arange(coarse)[:, None] + numpy.arange(8)[None, :] / 8) * (length / coarse)
            reference = antiderivative_at(grid, values[1:], offsets[1:], at).reshape(2, coarse, 8)
        return float(numpy.abs(ours - reference).max())

    # the measured error is about the truncation twice (see extended_error), plus rounding and the floor;
    # the search coarsens from the first mesh, compared with it, else refines it, compared with twice as many
    target = tolerance / 4
    most = 2.0 if len(samples) > MESH_SAMPLES else 1.25
    x_on(first, 1)
    panels = first
    while panels > 1:  # each candidate a count that divides the samples where one is near: the one then measured
        coarser = _dividing(math.ceil(panels / 2), samples, most)
        if coarser >= panels or difference(coarser, first) > target:
            break
        panels = coarser
    if panels == first:
        while difference(panels, 2 * panels) > target:
            panels *= 2
            if 4 * panels * DEGREE > max_nodes:
                return None
    for _ in range(EQUAL_TRIES):
        panels = _dividing(panels, samples, most)
        grid = mesh(numpy.linspace(0.0, length, panels + 1), samples)
        if panels not in found:  # else the probe's values: the same points
            found[panels] = grid, on_mesh(grid, turning_rate, alpha, x0)
            spent[0] += grid.points.size
        ours = found[panels][1]
        floor = conditioning_floor(grid, turning_rate, alpha, x0, ours[0][:1])
        if floor > tolerance / 2:  # below the conditioning floor: the adaptive mesh says so
            return None
        error, floor = with_floor(extended_error(grid, turning_rate, alpha, x0, samples, ours), grid, turning_rate,
                                  alpha, x0, samples, floor)
        spent[0] += 2 * grid.points.size  # the rate in extended precision on the bisected grid
        if error <= tolerance:
            return _decision(grid, error, floor, MEASURED, tolerance, alpha, samples, spent[0], measured=ours)
        panels *= 2
        if 2 * panels * DEGREE > max_nodes:
            break
    return None


def _dividing(panels, samples, most):
    """The smallest count from `panels` to `most` times as many that divides the sample intervals
    evenly (one map then serves every panel's samples), else `panels`."""
    intervals = len(samples) - 1
    if intervals < 1:
        return panels
    counts = numpy.arange(panels, math.floor(most * panels) + 1)
    even = counts[intervals % counts == 0]
    return int(even[0]) if even.size else panels


def _spread(samples):
    """At most MEASURED_SAMPLES of the samples, evenly spread, the first and the last among them."""
    if samples.size <= MEASURED_SAMPLES:
        return samples
    return samples[numpy.unique(numpy.linspace(0, samples.size - 1, MEASURED_SAMPLES).round().astype(int))]


def adaptive_mesh(turning_rate, alpha, x0, length, tolerance, max_nodes, breaks, samples, unit=1.0):
    """The adaptive mesh: theta (to tolerance / (2 L)), then x (to tolerance / 2), joined; with the
    error of the float64 centerline on it (`extended_error` and `conditioning_floor`, else the
    coefficient tails and `propagated`). Panels graded at a dip or bump are kept."""
    theta = antiderivative(lambda s: turning_rate(s)[None, :], length, tolerance / (2 * length), max_nodes=max_nodes,
                           panel_length=FIRST_PANEL * unit, breakpoints=breaks)
    # the tangent turns fastest where theta' peaks: start x on theta's mesh
    x = antiderivative(_position_integrand(reduced_angle(theta.edges, turning_rate), alpha), length, tolerance / 2,
                       start=(x0, 0.0, 0.0), max_nodes=max_nodes, panel_length=FIRST_PANEL * unit, breakpoints=theta.edges[1:-1])
    finest = numpy.union1d(theta.edges, x.edges)
    # where x's integrand is at its noise, its bisections buy nothing: theta's coarser mesh is kept
    # when its measured error already meets the tolerance
    for edges in ([theta.edges] if finest.size > theta.edges.size else []) + [finest]:
        grid = mesh(edges, samples)
        error, how = extended_error(grid, turning_rate, alpha, x0, samples), MEASURED
        if error is None:  # no extended precision: the finest mesh, with the modelled error
            grid = mesh(finest, samples)
            error, how = x.error + propagated(theta, x, alpha, length), "coefficient tails and a rounding model"
        error, floor = with_floor(error, grid, turning_rate, alpha, x0, samples)
        if error <= tolerance or how != MEASURED:
            break
    exhausted = "; ".join(f"{name}: {a.note}" for name, a in (("turning angle", theta), ("position", x)) if a.exhausted)
    return _decision(grid, error, floor, how, tolerance, alpha, samples, theta.evaluations + x.evaluations, exhausted)


def reduced_angle(edges, turning_rate):
    """theta modulo 2 pi at any points, from the rate on the given panels, the running sum in
    extended precision: the tangent it gives carries no rounding of a large theta, which would
    read as unresolved coefficients and make the mesh finer for nothing."""
    grid = mesh(edges, numpy.zeros(0))
    rates = turning_rate(grid.points).reshape(1, grid.panels, grid.degree)
    increments = product(rates, grid.total) * grid.half
    partial = increments.cumsum(axis=1, dtype=numpy.longdouble) - increments
    offsets = (partial % TWO_PI[partial.dtype]).astype(float)
    return lambda s: antiderivative_at(grid, rates, offsets, s)[0]


def conditioning_floor(grid, turning_rate, alpha, x0, rates=None):
    """What the centerline moves when its inputs move by their rounding: the rate theta' by a unit
    roundoff eps / 2 (x moves by v = sin(alpha) int theta (cos theta, sin theta) ds per unit relative
    change), alpha by eps / 2 (x by at most L per radian; a planar curve's pi / 2 is exact), and x0
    by one ulp, eps (a family computes it in a few roundings). No float64 computation gets below it.
    `rates`: theta' at the grid's points (1, panels, degree), when already evaluated."""
    sa = math.sin(alpha)
    rates = turning_rate(grid.points).reshape(1, grid.panels, grid.degree) if rates is None else rates
    theta, _, _ = integrate(grid, rates, (0.0,))
    _, _, v = integrate(grid, numpy.concatenate([sa * theta * numpy.cos(theta), sa * theta * numpy.sin(theta)]), (0.0, 0.0))
    planar = alpha == PLANAR  # exactly pi / 2: not a rounded input
    return EPS * (float(numpy.hypot(*v)) / 2 + abs(x0) + (0.0 if planar else float(grid.edges[-1]) * abs(alpha) / 2))


def extended_error(grid, turning_rate, alpha, x0, samples, ours=None):
    """Error of x computed in float64 on `grid`, at the samples and at three points inside every
    panel (between samples, where an interpolant errs most), measured rather than modelled.

    The same computation in extended precision (numpy.longdouble) on the bisected grid differs from
    the float64 one by the grid's truncation and rounding (and the bisection's truncation, far
    smaller): error <= |x64 - x_fine| + x_fine's truncation + x_fine's rounding, and x_fine's
    truncation is at most what the coarser float64 computation measures against it, |x64 - x_fine|:
    error <= 2 |x64 - x_fine| + x_fine's rounding. None where there is no extended precision, or the
    rate does not keep it. `ours`: the float64 (values, offsets) of on_mesh on the grid, when they
    are already computed.
    """
    if LONG_EPS > EPS / 100:
        return None
    samples = numpy.asarray(samples, dtype=float)
    halves = bare_mesh(bisected(grid.edges), dtype=numpy.longdouble)
    fine_values, fine_offsets = on_mesh(halves, turning_rate, alpha, x0)
    if fine_values.dtype != numpy.longdouble:
        return None
    values, offsets = on_mesh(grid, turning_rate, alpha, x0) if ours is None else ours  # float64 as every call evaluates it
    per_panel = aligned(grid.edges, samples) if grid.sample_count == samples.size else None
    if per_panel is not None:  # by maps shared by every panel, at a spread of the samples and the panels' quarters
        chosen, fine = _on_layout(grid, halves, fine_values, fine_offsets, samples, per_panel)
        ours = (_ended(grid, values, offsets, at_fractions(grid.half, values[1:], offsets[1:], chosen, per_panel)),
                at_fractions(grid.half, values[1:], offsets[1:], (1, 2, 3), 4).reshape(2, -1))
    else:
        lo, width = grid.edges[:-1], numpy.diff(grid.edges)
        inside = (lo[:, None] + width[:, None] * numpy.array([0.25, 0.5, 0.75])).reshape(-1)
        ours_inside = antiderivative_at(grid, values[1:], offsets[1:], inside)  # anywhere: from the coefficients
        spread = _spread(samples)  # every panel is looked inside anyway: a spread of the samples is enough
        if grid.sample_count == samples.size:
            chosen = at_samples(grid, values[1:], offsets[1:])[:, numpy.searchsorted(samples, spread)]
        else:
            chosen = at_samples(mesh(grid.edges, spread), values[1:], offsets[1:])
        ours = chosen, ours_inside
        fine = tuple(antiderivative_at(halves, fine_values[1:], fine_offsets[1:], at) for at in (spread, inside))
    # rounding of the extended sums, and of theta carried into x (uncorrelated from point to point)
    nodes, length = halves.points.size, float(grid.edges[-1])
    largest = max(float(numpy.abs(part).max()) for part in fine)
    rounding = LONG_EPS * (math.sqrt(nodes) * largest + length * float(numpy.abs(fine_offsets[0]).max()) / math.sqrt(nodes))
    on_samples, between = (_measured(*parts) for parts in zip(ours, fine))
    return max(on_samples, between) + rounding


def bisected(edges):
    """The edges with every panel's middle added."""
    both = numpy.empty(2 * edges.size - 1)
    both[::2], both[1::2] = edges, (edges[:-1] + edges[1:]) / 2
    return both


def _measured(ours, fine):
    """|ours - fine| (truncation and rounding), twice: the second bounds fine's own truncation."""
    return 2 * float(numpy.abs(ours - fine).max())


def _on_layout(grid, halves, values, offsets, samples, per_panel):
    """x in extended precision on the bisected grid `halves` at a spread of the samples, which lie
    alike in every panel of the grid (see spectral.aligned), and at the quarters of the grid's panels
    (where at_fractions evaluates the float64 x), by products with maps shared by every panel:
    (the samples measured in each panel, (x at them and at the end, x at the quarters)). The maps'
    points are the samples to the samples' rounding: each value is moved to its sample along the
    tangent (to first order: the second is below 1e-25 of x)."""
    panels = grid.panels
    every = max(1, math.ceil(panels * per_panel / MEASURED_SAMPLES))
    chosen = numpy.arange(0, per_panel, every)
    measured = numpy.append((numpy.arange(panels)[:, None] * per_panel + chosen).reshape(-1), samples.size - 1)
    targets = samples[measured[:-1]].astype(numpy.longdouble).reshape(panels, -1)
    lo, hi = grid.edges[:-1].astype(numpy.longdouble), grid.edges[1:].astype(numpy.longdouble)
    quarters = lo[:, None] + (hi - lo)[:, None] * (numpy.arange(1, 4, dtype=numpy.longdouble) / 4)
    left, right = 2 * chosen < per_panel, 2 * chosen >= per_panel
    lefts, rights = slice(0, None, 2), slice(1, None, 2)
    # the samples and the inside points in one product per half, on the common denominator
    # 4 per_panel: the point k / per_panel of a panel is the point 2 k / per_panel of its left half,
    # 2 k - per_panel of its right one; its quarters are the halves' middles and ends
    whole = 4 * per_panel
    count, on_left = chosen.size, int(left.sum())
    fine_left = _moved(halves, values, offsets, lefts, numpy.r_[8 * chosen[left], 2 * per_panel], whole,
                       numpy.concatenate([targets[:, left], quarters[:, :1]], axis=1))
    fine_right = _moved(halves, values, offsets, rights, numpy.r_[8 * chosen[right] - whole, 0, 2 * per_panel],
                        whole, numpy.concatenate([targets[:, right], quarters[:, 1:]], axis=1))
    fine = numpy.concatenate([fine_left[:, :, :on_left], fine_right[:, :, :count - on_left]], axis=2)
    fine_inside = numpy.concatenate([fine_left[:, :, on_left:], fine_right[:, :, count - on_left:]], axis=2)
    return chosen, (_ended(halves, values, offsets, fine), fine_inside.reshape(2, -1))


def _moved(on, values, offsets, which, numerators, denominator, targets):
    """x at x = -1 + 2 k / denominator of the panels `which` of the mesh `on`, moved along the
    tangent to `targets` (panels, points): (2, panels, points)."""
    half, lo = on.half[which], on.edges[:-1][which].astype(values.dtype)
    numerators = numpy.asarray(numerators)
    found = at_fractions(half, values[1:, which], offsets[1:, which], numerators, denominator)
    # the move is a few units of rounding of s: the tangent along it is needed to a few digits only
    tangent = product(values[1:, which].astype(float), fraction_values(on.degree, numerators, denominator))
    placed = lo[:, None] + 2 * half[:, None] * (numerators.astype(values.dtype) / denominator)
    return found + tangent * (targets - placed)


def _ended(grid, values, offsets, found):
    """found (components, panels, points) flattened, with x at the grid's end appended."""
    end = at_fractions(grid.half[-1:], values[1:, -1:], offsets[1:, -1:], (1,), 1)[:, 0, :]
    return numpy.concatenate([found.reshape(found.shape[0], -1), end], axis=1)


def propagated(theta, x, alpha, length):
    """Error that theta's error carries into x(L) = int t(theta): |dt/dtheta| = sin(alpha).

    Truncation accumulates along s and is bounded by L sin(alpha) max|d theta|; the pointwise
    rounding of theta's values is uncorrelated from node to node, so the quadrature of x averages
    it: its contribution is estimated as sin(alpha) rounding L / sqrt(nodes), the probabilistic
    rounding model, rather than the worst case L sin(alpha) rounding.
    """
    return abs(math.sin(alpha)) * length * (theta.truncation + theta.rounding / math.sqrt(max(1, x.nodes)))


@lru_cache(maxsize=64)
def _mesh(length, panels, degree):
    """The Chebyshev points of `panels` equal panels on [0, length], flat and read-only."""
    lo = numpy.linspace(0.0, length, panels + 1)[:-1]
    points = nodes(lo, lo + length / panels, degree).reshape(-1)
    points.flags.writeable = False
    return points


def fixed_end_point(turning_rate, alpha, x0, length, panels, degree=DEGREE):
    """x(L) alone on a fixed mesh: theta at the points by the integration matrix, x(L) by Fejer's rule.

    The fixed-mesh spectral quadrature (spectral.fixed for theta, then for x) with nothing built
    that the end point does not need.
    """
    half = length / (2 * panels)
    integrate, weights = node_integration(degree)
    rates = turning_rate(_mesh(float(length), panels, degree)).reshape(panels, degree)
    increments = half * product(rates, weights)
    long = panels > 64  # many panels: sum in extended precision
    offsets = (numpy.cumsum(increments, dtype=numpy.longdouble).astype(float) if long else numpy.cumsum(increments)) - increments
    theta = half * product(rates, integrate) + offsets[:, None]
    sines, cosines = product(numpy.sin(theta), weights), product(numpy.cos(theta), weights)
    if long:
        sines, cosines = sines.astype(numpy.longdouble), cosines.astype(numpy.longdouble)
    sa = math.sin(alpha)
    return numpy.array([x0 - sa * half * float(sines.sum()), sa * half * float(cosines.sum()), axis_cosine(alpha) * length]), panels * degree


def placement(scene, fields):
    """Rotation R and offset so that x = R x_canonical + offset honours the scene's initial frame and position."""
    if scene.initial_frame is None:
        rotation = numpy.eye(3)
    else:
        tangent, normal = (numpy.array(unit(v), dtype=float) for v in scene.initial_frame)  # 1e308 or 1e-320 components
        normal = normal - normal.dot(tangent) * tangent
        normal /= numpy.linalg.norm(normal)
        user = numpy.column_stack([tangent, normal, numpy.cross(tangent, normal)])
        canonical = numpy.column_stack([v[:, 0] for v in canonical_frame(numpy.zeros(1), fields.axis_angle)])
        rotation = user @ canonical.T
    start = numpy.array([fields.initial_radius, 0.0, 0.0]) if scene.family != "straight" else numpy.zeros(3)
    target = numpy.array(scene.initial_position) if scene.initial_position is not None else start
    return rotation, target - rotation @ start
