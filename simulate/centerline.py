"""Centerlines from the turning angle: theta(s) = int theta', tangent t(theta), x = int t.

The frame of a Lancret helix with axis z is t = (-sin a sin theta, sin a cos theta, cos a),
n = (-cos theta, -sin theta, 0), b = t x n (planar curves: a = pi/2). Closed forms are used where
the turning rate allows them (constant rate; rate A / B with B linear); otherwise both integrals
are adaptive piecewise-Chebyshev antiderivatives.
"""
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy

from .expressions import linear_coefficients
from .errors import SceneError
from .features import breakpoints
from .spectral import DEGREE, MAX_NODES, antiderivative, node_integration, nodes

ROUNDING = 4 * numpy.finfo(float).eps


@dataclass
class Curve:
    angle: Callable  # theta(s)
    position: Callable  # canonical x(s), shape (3, n)
    method: str
    error: float
    evaluations: int
    converged: bool = True
    note: str = ""


def canonical_frame(theta, alpha):
    """t, n, b (each shape (3, n)) for turning angles theta and axis angle alpha."""
    sa, ca = math.sin(alpha), math.cos(alpha)
    tangent = canonical_tangent(theta, alpha)
    normal = numpy.stack([-numpy.cos(theta), -numpy.sin(theta), numpy.zeros_like(theta)])
    binormal = numpy.stack([ca * numpy.sin(theta), -ca * numpy.cos(theta), numpy.full_like(theta, sa)])
    return tangent, normal, binormal


def canonical_tangent(theta, alpha):
    """t alone (shape (3,) + theta.shape): what the position integral needs."""
    sa = math.sin(alpha)
    return numpy.stack([-sa * numpy.sin(theta), sa * numpy.cos(theta), numpy.full_like(theta, math.cos(alpha))])


def rate_kind(scene):
    if scene.family in ("ring", "circular-helix"):
        return "constant", None
    if scene.family in ("planar", "generalized-helix"):
        line = linear_coefficients(scene.bending)
        if line is not None:
            return ("constant", None) if line[1] == 0 else ("linear", line)
    return "general", None


def curve(scene, fields):
    """The turning angle and canonical centerline of the scene, with method and error estimate."""
    if fields.curve is not None:  # the family integrated them itself (elastica, design)
        return fields.curve
    alpha, x0, length = fields.axis_angle, fields.initial_radius, scene.length
    sa, ca = math.sin(alpha), math.cos(alpha)
    kind, line = rate_kind(scene)
    if kind == "constant":
        rate = float(fields.turning_rate(numpy.array([0.0]))[0])
        angle = lambda s: rate * numpy.asarray(s, dtype=float)
        def position(s):
            s = numpy.asarray(s, dtype=float)
            return numpy.stack([x0 - sa * (1 - numpy.cos(rate * s)) / rate, sa * numpy.sin(rate * s) / rate, ca * s])
        # theta = rate s carries its relative rounding into x through |dx/dtheta| = sin(a) / rate: eps s
        return Curve(angle, position, "closed form (constant turning rate)",
                     ROUNDING * (abs(x0) + 2 * length + 2 / abs(rate)) if rate else ROUNDING * length, 1)
    if kind == "linear":
        b0, b1 = line
        strength = float(fields.turning_rate(numpy.array([0.0]))[0]) * b0  # theta' = strength / B
        a = strength / b1
        angle = lambda s: a * numpy.log1p(b1 * numpy.asarray(s, dtype=float) / b0)
        def position(s):
            s = numpy.asarray(s, dtype=float)
            u, theta = 1 + b1 * s / b0, angle(s)
            scale = b0 / b1 / (1 + a * a)
            sine_integral = scale * (u * (numpy.sin(theta) - a * numpy.cos(theta)) + a)
            cosine_integral = scale * (u * (numpy.cos(theta) + a * numpy.sin(theta)) - 1)
            return numpy.stack([x0 - sa * sine_integral, sa * cosine_integral, ca * s])
        # theta's relative rounding reaches x through |dx/dtheta| = sin(a) B / strength
        largest = max(b0, b0 + b1 * length)
        return Curve(angle, position, "closed form (B linear: logarithmic turning angle)",
                     ROUNDING * (abs(x0) + 2 * length + abs(float(angle(length))) * largest / abs(strength)), 1)
    try:
        return spectral_curve(fields.turning_rate, alpha, x0, length, scene.tolerance,
                              scene.max_nodes, breakpoints(fields.bending, length))
    except FloatingPointError as error:
        raise SceneError(f"scene {scene.path.name}: centerline", str(error)) from None


def _position_integrand(angle, alpha):
    return lambda s: canonical_tangent(angle(s), alpha)


def spectral_curve(turning_rate, alpha, x0, length, tolerance, max_nodes=MAX_NODES, breaks=()):
    """Adaptive spectral centerline: theta to tolerance / (2 L), then x to tolerance / 2.

    `breaks`: initial panel edges where the rate spikes (see features.breakpoints).
    """
    theta = antiderivative(lambda s: turning_rate(s)[None, :], length, tolerance / (2 * length), max_nodes=max_nodes,
                           breakpoints=breaks)
    angle = lambda s: theta(numpy.asarray(s, dtype=float))[0]
    # the tangent turns fastest where theta' peaks: start x on theta's mesh
    x = antiderivative(_position_integrand(angle, alpha), length, tolerance / 2, start=(x0, 0.0, 0.0), max_nodes=max_nodes,
                       breakpoints=theta.edges[1:-1] if len(breaks) else ())
    error = x.error + propagated(theta, x, alpha, length)
    if theta.exhausted or x.exhausted:
        note = "; ".join(f"{name}: {a.note}" for name, a in (("turning angle", theta), ("position", x)) if a.exhausted)
    elif error > tolerance:
        note = (f"error estimate {error:.3g} above the tolerance {tolerance:g} (turning angle: truncation "
                f"{theta.truncation:.2g}, rounding {theta.rounding:.2g}; position: {x.error:.2g})")
    else:
        note = ""
    return Curve(angle, x, "spectral (adaptive piecewise Chebyshev, turning angle then position)", error,
                 theta.evaluations + x.evaluations, not note, note)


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
    increments = half * (rates @ weights)
    long = panels > 64  # many panels: sum in extended precision
    offsets = (numpy.cumsum(increments, dtype=numpy.longdouble).astype(float) if long else numpy.cumsum(increments)) - increments
    theta = half * (rates @ integrate) + offsets[:, None]
    sines, cosines = numpy.sin(theta) @ weights, numpy.cos(theta) @ weights
    if long:
        sines, cosines = sines.astype(numpy.longdouble), cosines.astype(numpy.longdouble)
    sa = math.sin(alpha)
    return numpy.array([x0 - sa * half * float(sines.sum()), sa * half * float(cosines.sum()), math.cos(alpha) * length]), panels * degree


def placement(scene, fields):
    """Rotation R and offset so that x = R x_canonical + offset honours the scene's initial frame and position."""
    if scene.initial_frame is None:
        rotation = numpy.eye(3)
    else:
        tangent, normal = (numpy.array(v, dtype=float) for v in scene.initial_frame)
        tangent /= numpy.linalg.norm(tangent)
        normal = normal - normal.dot(tangent) * tangent
        normal /= numpy.linalg.norm(normal)
        user = numpy.column_stack([tangent, normal, numpy.cross(tangent, normal)])
        canonical = numpy.column_stack([v[:, 0] for v in canonical_frame(numpy.zeros(1), fields.axis_angle)])
        rotation = user @ canonical.T
    start = numpy.array([fields.initial_radius, 0.0, 0.0]) if scene.family != "straight" else numpy.zeros(3)
    target = numpy.array(scene.initial_position) if scene.initial_position is not None else start
    return rotation, target - rotation @ start
