"""Piecewise-Chebyshev antiderivatives: spectral accuracy, an error estimate, a node budget.

Every panel carries the same number of first-kind Chebyshev points, so the map from values to
coefficients and the integration map are two small matrices computed once; a whole mesh of panels
is evaluated with one call of the integrand and one matrix product. Adaptivity bisects, in one
batch per round, the panels whose coefficient tail is above their share of the tolerance.
"""
from dataclasses import dataclass
from functools import lru_cache

import numpy
from numpy.polynomial import chebyshev

DEGREE = 32  # Chebyshev points per panel
TAIL = 3  # trailing coefficients whose size estimates the truncation error
EPS = numpy.finfo(float).eps
ROUNDING_FLOOR = 64 * EPS  # a tail below this, relative to the panel's values, is rounding noise
MAX_NODES = 2 ** 21
LONG_EPS = float(numpy.finfo(numpy.longdouble).eps)
NOISE = 1e-8  # relative tails below this may be noise rather than truncation
CHUNK = 1 << 15  # points evaluated at once


@lru_cache(maxsize=None)
def rule(degree):
    """(points on [-1, 1], values -> coefficients, coefficients -> antiderivative coefficients)."""
    k = numpy.arange(degree)
    points = numpy.cos(numpy.pi * (k + 0.5) / degree)
    to_coefficients = 2.0 / degree * numpy.cos(numpy.pi * numpy.outer(k + 0.5, k) / degree)  # [node, coefficient]
    to_coefficients[:, 0] /= 2
    integrate = numpy.stack([chebyshev.chebint(row, lbnd=-1) for row in numpy.eye(degree)], axis=1)  # [degree+1, degree]
    return points, to_coefficients, integrate


@lru_cache(maxsize=None)
def node_basis(degree):
    """T_k at the degree Chebyshev points, [k, node], for k = 0 .. degree."""
    points = rule(degree)[0]
    return numpy.cos(numpy.arange(degree + 1)[:, None] * numpy.arccos(points)[None, :])


@lru_cache(maxsize=None)
def node_integration(degree):
    """(M, w): values at the points -> integral of the interpolant from -1 to each point (f @ M),
    and to 1 (f @ w: Fejer's first rule). Both are products of the matrices of `rule`."""
    _, to_coefficients, integrate = rule(degree)
    antiderivative_of = to_coefficients @ integrate.T  # [node, antiderivative coefficient]
    return antiderivative_of @ node_basis(degree), antiderivative_of.sum(axis=1)


@dataclass
class Antiderivative:
    """F(s) = F(0) + int_0^s f, piecewise Chebyshev; `error` estimates max |F - exact|.

    error = truncation + rounding: `truncation` (the coefficient tails and the rounding of the
    running sum) accumulates along s; `rounding` (float64 values, 2 eps |F|) is pointwise.
    Where the tails are at the noise level they are summed in quadrature, as independent errors.
    """
    edges: numpy.ndarray  # (panels + 1,)
    coefficients: numpy.ndarray  # (components, panels, degree + 1), on each panel mapped to [-1, 1]
    truncation: float
    rounding: float
    evaluations: int
    converged: bool
    note: str = ""
    exhausted: bool = False  # the node budget ran out

    @property
    def error(self):
        return self.truncation + self.rounding

    @property
    def nodes(self):
        return self.coefficients.shape[1] * (self.coefficients.shape[2] - 1)

    def __call__(self, points):
        points = numpy.asarray(points, dtype=float)
        flat = points.reshape(-1)
        values = numpy.empty((self.coefficients.shape[0], flat.size))
        for first in range(0, flat.size, CHUNK):  # bounded memory however many points
            values[:, first:first + CHUNK] = self._evaluate(flat[first:first + CHUNK])
        return values.reshape((values.shape[0],) + points.shape)

    def _evaluate(self, flat):
        panel = numpy.clip(numpy.searchsorted(self.edges, flat, side="right") - 1, 0, self.edges.size - 2)
        lo, hi = self.edges[panel], self.edges[panel + 1]
        x = (2 * flat - lo - hi) / (hi - lo)
        c = self.coefficients[:, panel, :]  # (components, points, degree + 1)
        # T_k(x) = cos(k arccos x): one vectorised step instead of a recurrence over k
        basis = numpy.cos(numpy.arccos(numpy.clip(x, -1.0, 1.0))[:, None] * numpy.arange(c.shape[2]))
        return numpy.einsum("cpk,pk->cp", c, basis)

    @property
    def end(self):
        return self.coefficients[:, -1, :].sum(axis=1)



def nodes(lo, hi, degree):
    """The Chebyshev points of each panel, (panels, degree)."""
    return lo[:, None] + ((hi - lo) / 2)[:, None] * (rule(degree)[0][None, :] + 1)


def _coefficients(integrand, lo, hi, degree):
    """Chebyshev coefficients (components, panels, degree) of the integrand on each panel."""
    points = nodes(lo, hi, degree)
    values = numpy.atleast_2d(integrand(points.reshape(-1)))
    values = values.reshape(values.shape[0], lo.size, degree)
    if not numpy.all(numpy.isfinite(values)):
        bad = points.reshape(-1)[numpy.argmax(~numpy.all(numpy.isfinite(values.reshape(values.shape[0], -1)), axis=0))]
        raise FloatingPointError(f"the integrand is not finite at s = {bad:.17g}")
    return values @ rule(degree)[1]


def _tails(coefficients, lo, hi):
    """Per panel: the tail (truncation estimate) and the tail relative to the panel's largest coefficient."""
    size = numpy.abs(coefficients)
    tail = size[:, :, -TAIL:].max(axis=(0, 2))
    relative = tail / numpy.maximum(size.max(axis=(0, 2)), numpy.finfo(float).tiny)
    return tail * (hi - lo), relative


def _assemble(coefficients, lo, hi, tails, noisy, start, evaluations, converged, note=""):
    """Antiderivative from per-panel integrand coefficients (panels sorted by lo).

    Tails above the noise add up linearly (truncation); tails at the noise level and the rounding
    of the running sum add up like independent errors, in quadrature (probabilistic rounding model).
    """
    series = coefficients @ rule(coefficients.shape[2])[2].T  # zero at each panel's left end
    series *= ((hi - lo) / 2)[None, :, None]
    increments = series.sum(axis=2)
    components = coefficients.shape[0]
    first = numpy.zeros(components) if start is None else numpy.asarray(start, dtype=float)
    # many panels: the running sum in extended precision, else its rounding would dominate
    summation, summation_eps = (numpy.longdouble, LONG_EPS) if lo.size > 64 else (float, EPS)
    partial = numpy.cumsum(increments, axis=1, dtype=summation)
    partial += first[:, None]
    running = numpy.empty_like(increments)
    running[:, 0], running[:, 1:] = first, partial[:, :-1]
    series[:, :, 0] += running
    magnitude = float(numpy.abs(partial).max())
    # truncation (the tails), the float64 rounding of each value, and the extended-precision sum
    truncation = (float(tails[~noisy].sum()) + float(numpy.sqrt(numpy.sum(tails[noisy] ** 2)))
                  + numpy.sqrt(lo.size) * summation_eps * magnitude)
    return Antiderivative(numpy.append(lo, hi[-1]), series, truncation, 2 * EPS * magnitude, evaluations, converged, note)


def fixed(integrand, length, panels, degree=DEGREE, start=None):
    """Antiderivative on `panels` equal panels of `degree` points each (no adaptivity)."""
    edges = numpy.linspace(0.0, length, panels + 1)
    lo, hi = edges[:-1], edges[1:]
    coefficients = _coefficients(integrand, lo, hi, degree)
    tails, relative = _tails(coefficients, lo, hi)
    return _assemble(coefficients, lo, hi, tails, relative <= ROUNDING_FLOOR, start, coefficients.shape[1] * coefficients.shape[2], True)


def antiderivative(integrand, length, tolerance, start=None, max_nodes=MAX_NODES, panel_length=8.0, degree=DEGREE,
                   breakpoints=()):
    """Adaptive antiderivative on [0, length] of a vectorised integrand returning (components, n).

    Panels are bisected until each panel's tail, times its width, is below its share of
    `tolerance` or at the rounding floor of its values. `converged` is False, with a `note`, when
    the node budget ran out first or the total error estimate is still above `tolerance`.
    `breakpoints` are extra initial edges, where the integrand is known to change fast.
    """
    count = max(1, int(numpy.ceil(length / panel_length)))
    edges = numpy.union1d(numpy.linspace(0.0, length, count + 1), [b for b in breakpoints if 0.0 < b < length])
    lo, hi = edges[:-1], edges[1:]
    parent = numpy.full(lo.size, numpy.inf)  # relative tail of the panel each one was cut from
    done = []  # (lo, hi, coefficients, tails, met, noisy)
    evaluations, note = 0, ""
    while lo.size:
        coefficients = _coefficients(integrand, lo, hi, degree)
        evaluations += lo.size * degree
        tails, relative = _tails(coefficients, lo, hi)
        share = tolerance * (hi - lo) / length
        at_floor = relative <= ROUNDING_FLOOR
        # halving a resolved panel shrinks its tail by orders of magnitude; a small tail that
        # halving leaves alike is noise (rounding of the integrand's own arguments): stop there
        noise = (relative < NOISE) & (relative > parent / 4)
        refine = (tails > share) & ~at_floor & ~noise & ((hi - lo) > length * 1e-13)
        panels_after = sum(d[0].size for d in done) + lo.size + int(refine.sum())
        if refine.any() and panels_after * degree > max_nodes:
            note = f"node budget {max_nodes} reached before the tolerance {tolerance:g}"
            refine[:] = False
        keep = ~refine
        done.append((lo[keep], hi[keep], coefficients[:, keep], tails[keep], tails[keep] <= share[keep],
                     (noise | at_floor)[keep]))
        middle = (lo[refine] + hi[refine]) / 2
        parent = numpy.tile(relative[refine], 2)
        lo, hi = numpy.concatenate([lo[refine], middle]), numpy.concatenate([middle, hi[refine]])
    lo, hi = (numpy.concatenate([d[i] for d in done]) for i in (0, 1))
    coefficients = numpy.concatenate([d[2] for d in done], axis=1)
    tails = numpy.concatenate([d[3] for d in done])
    met = numpy.concatenate([d[4] for d in done])
    noisy = numpy.concatenate([d[5] for d in done])
    order = numpy.argsort(lo)
    result = _assemble(coefficients[:, order], lo[order], hi[order], tails[order], noisy[order], start, evaluations, False)
    # each panel's share is how refinement is steered; what is vouched for is the total estimate
    if not note and result.error > tolerance:
        worst = lo[order][numpy.argmax(~met[order])] if not met.all() else lo[order][0]
        note = f"rounding floor reached before the tolerance {tolerance:g} (estimate {result.error:.3g}) near s = {worst:.6g}"
    result.converged, result.note, result.exhausted = not note, note, note.startswith("node budget")
    return result
