"""Piecewise-Chebyshev antiderivatives: spectral accuracy, an error estimate, a node budget.

Every panel carries the same number of first-kind Chebyshev points, so the map from values to
coefficients and the integration map are two small matrices computed once; a whole mesh of panels
is evaluated with one call of the integrand and one matrix product. Adaptivity bisects, in one
batch per round, the panels whose coefficient tail is above their share of the tolerance.
"""
import contextlib
from dataclasses import dataclass, field
from functools import lru_cache

import numpy
from numpy.polynomial import chebyshev

from ..scene.budgets import MAX_NODES

try:
    from threadpoolctl import ThreadpoolController
except ImportError:  # then products run as BLAS is set up
    ThreadpoolController = None

DEGREE = 32  # Chebyshev points per panel
PANEL_LENGTH = 8.0  # the adaptive integrals' first mesh: one panel per 8 length units (a scene's unit u, see families.length_unit)
TAIL = 3  # trailing coefficients whose size estimates the truncation error
EPS = numpy.finfo(float).eps
ROUNDING_FLOOR = 64 * EPS  # a tail below this, relative to the panel's values, is rounding noise
LONG_EPS = float(numpy.finfo(numpy.longdouble).eps)
NOISE = 1e-8  # relative tails below this may be noise rather than truncation
CHUNK = 1 << 15  # points evaluated at once
MESH_SAMPLES = 1 << 16  # samples whose maps a Mesh keeps
DENSE_PANELS = 4  # a mesh of at most this many panels integrates by one matrix product (see Mesh.dense)
TWO_PI = {numpy.dtype(float): 2 * numpy.pi, numpy.dtype(numpy.longdouble): 2 * numpy.arccos(numpy.longdouble(-1))}


# multiply-adds above which OpenBLAS splits a product over threads (its gemm threshold, 65536 x
# GEMM_MULTITHREAD_THRESHOLD = 4); below it a product runs on one thread anyway, and limiting the
# threads (about 50 us a time) would cost more than the product
SERIAL_WORK = 1 << 18


@lru_cache(maxsize=1)
def _blas():
    """The BLAS libraries' thread controls, looked up once per process (None without threadpoolctl)."""
    return None if ThreadpoolController is None else ThreadpoolController()


def one_blas_thread():
    """A context in which BLAS runs on one thread (threadpoolctl; a no-op without it): for the closed ring's
    many small products and factorisations, which two OpenBLAS threads on a loaded machine made up to 5x slower."""
    controller = _blas()
    return contextlib.nullcontext() if controller is None else controller.limit(limits=1, user_api="blas")


def product(a, b):
    """a @ b, on one BLAS thread when it is float64 and big enough to be split: the products here
    are too small to gain from threads, and on a loaded 2-core machine OpenBLAS's two threads made
    them 30-70x slower (measured: (2, 160, 32) @ (32, 625) 48-98 ms on two threads, 1.4 ms on one)."""
    if a.dtype == numpy.float64 and a.size * (b.shape[-1] if b.ndim > 1 else 1) > SERIAL_WORK:
        controller = _blas()
        if controller is not None:
            with controller.limit(limits=1, user_api="blas"):
                return _times(a, b)
    return _times(a, b)


def _times(a, b):
    """a @ b, a stack times one matrix (or vector) as one 2-d product: numpy.dot of the flattened
    stack, one BLAS call instead of one per matrix of the stack, and for numpy.longdouble (no BLAS)
    about twice as fast as matmul's loop (measured: (4, 32) @ (32, 650) 356 us against 726 us)."""
    if a.ndim > 2 and b.ndim <= 2 and a.dtype == b.dtype:
        return numpy.dot(a.reshape(-1, a.shape[-1]), b).reshape(a.shape[:-1] + b.shape[1:])
    if a.ndim <= 2 and b.ndim <= 2 and a.dtype == b.dtype:
        return numpy.dot(a, b)
    return a @ b


@lru_cache(maxsize=None)
def rule(degree, dtype=float):
    """(points on [-1, 1], values -> coefficients, coefficients -> antiderivative coefficients), in `dtype`."""
    dtype = numpy.dtype(dtype)
    pi = numpy.arccos(numpy.array(-1.0, dtype=dtype))  # pi to the precision of dtype
    k = numpy.arange(degree, dtype=dtype)
    points = numpy.cos(pi * (k + 0.5) / degree)
    to_coefficients = 2 / dtype.type(degree) * numpy.cos(pi * numpy.outer(k + 0.5, k) / degree)  # [node, coefficient]
    to_coefficients[:, 0] /= 2
    integrate = numpy.stack([chebyshev.chebint(row, lbnd=-1) for row in numpy.eye(degree, dtype=dtype)], axis=1)  # [degree+1, degree]
    return points, to_coefficients, integrate


@lru_cache(maxsize=None)
def sample_rule(degree, dtype=float):
    """(points, M, w, A) in `dtype`: values at the points -> integral of the interpolant from -1 to
    each point (f @ M) and to 1 (f @ w: Fejer's first rule); A[k, j] maps the value at point j to
    the k-th Chebyshev coefficient of the antiderivative (zero at -1)."""
    points, to_coefficients, integrate = rule(degree, dtype)
    antiderivative_of = to_coefficients @ integrate.T  # [node, antiderivative coefficient]
    basis = numpy.cos(numpy.arange(degree + 1, dtype=points.dtype)[:, None] * numpy.arccos(points)[None, :])  # T_k at the points
    return points, antiderivative_of @ basis, antiderivative_of.sum(axis=1), antiderivative_of.T


def node_integration(degree):
    """(M, w) of sample_rule, in float64."""
    return sample_rule(degree)[1:3]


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
    return product(values, rule(degree)[1])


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
    series = product(coefficients, rule(coefficients.shape[2])[2].T)  # zero at each panel's left end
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


def antiderivative(integrand, length, tolerance, start=None, max_nodes=MAX_NODES, panel_length=PANEL_LENGTH, degree=DEGREE,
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


@dataclass(frozen=True)
class Mesh:
    """Panels fixed once, with the maps from an integrand's values at their points to its
    antiderivative at the points, at given samples and at the end (see `integrate`, `at_samples`).

    The samples of each panel are evaluated by one small matrix product per panel: `blocks` holds
    the panel's weights padded to the fullest panel's count, `slot` where each sample lands. When
    padding would more than double the work (a few panels hold most samples), `weights` is used
    instead, gathered per sample. Beyond MESH_SAMPLES samples neither is kept: equal panels
    holding the same equally spaced samples share one map, `layout` (its points are the samples to
    the samples' own rounding, which extended_error counts); else the maps are built a chunk at a
    time when used. A mesh of few panels also keeps `dense`, the whole integration as
    one matrix, which `integrate` then applies in one product instead of panel sums.
    """
    edges: numpy.ndarray  # (panels + 1,) float64
    points: numpy.ndarray  # (panels * degree,) in dtype
    half: numpy.ndarray  # (panels,) half widths
    at_points: numpy.ndarray  # (degree, degree + 1): to the antiderivative at the points, then at the end
    total: numpy.ndarray  # (degree,): to the antiderivative at the end
    sample_panel: numpy.ndarray  # (samples,) panel of each sample
    weights: numpy.ndarray  # (samples, degree), half width included
    blocks: numpy.ndarray  # (panels, degree, fullest) or None
    slot: numpy.ndarray  # (samples,) position of each sample within its panel's block
    samples: numpy.ndarray = None  # kept where the maps are built when used (more than MESH_SAMPLES)
    dense: numpy.ndarray = None  # float64, at most DENSE_PANELS panels: values -> antiderivative at the points, left ends, end
    layout: numpy.ndarray = None  # equal panels, each holding the same equally spaced samples: (degree, per panel)
    _where: dict = field(default_factory=dict, compare=False)  # components -> indices into the products

    @property
    def panels(self):
        return self.half.size

    @property
    def degree(self):
        return self.total.size

    @property
    def sample_count(self):
        if self.layout is not None:
            return self.panels * self.layout.shape[1] + 1
        return (self.samples if self.weights is None else self.sample_panel).size


def mesh(edges, samples, degree=DEGREE, dtype=float):
    """The Mesh on `edges` for sorted `samples` in [edges[0], edges[-1]], computed in `dtype`."""
    points, _, total, to_antiderivative = sample_rule(degree, dtype)
    at_points = _at_points_and_end(degree, numpy.dtype(dtype))
    edges = numpy.asarray(edges, dtype=float)
    lo, hi = edges[:-1].astype(dtype), edges[1:].astype(dtype)
    half = (hi - lo) / 2
    flat = (lo[:, None] + half[:, None] * (points[None, :] + 1)).reshape(-1)
    # float64 only: BLAS makes the dense product one fast call; without BLAS (longdouble) its zeros cost
    # four times the panel sums' work
    few = half.size <= DENSE_PANELS and half.dtype == numpy.float64
    dense = _kept_dense(half.tobytes(), half.dtype.str, degree) if few else None
    samples = numpy.asarray(samples, dtype=float)
    # one map shared by every panel where the samples allow it (beyond MESH_SAMPLES, else built a chunk at a time)
    per_panel = aligned(edges, samples) if numpy.dtype(dtype) == numpy.dtype(float) else None
    if per_panel is not None:
        return Mesh(edges, flat, half, at_points, total, None, None, None, None, None, dense,
                    layout=uniform_weights(degree, per_panel))
    if samples.size > MESH_SAMPLES:  # the maps are built a chunk at a time when used: memory stays bounded
        return Mesh(edges, flat, half, at_points, total, None, None, None, None, samples, dense)
    if not samples.size:
        empty = numpy.zeros(0, dtype=int)
        return Mesh(edges, flat, half, at_points, total, empty, numpy.zeros((0, degree), dtype=dtype), None, empty,
                    samples, dense)
    panel = numpy.clip(numpy.searchsorted(edges, samples, side="right") - 1, 0, half.size - 1)
    x = numpy.clip((2 * samples.astype(dtype) - lo[panel] - hi[panel]) / (hi[panel] - lo[panel]), -1, 1)
    weights = half[panel][:, None] * product(chebyshev.chebvander(x, degree), to_antiderivative)  # T_k by their recurrence
    counts = numpy.bincount(panel, minlength=half.size)
    fullest = int(counts.max()) if samples.size else 0
    blocks = slot = None
    if samples.size and half.size * fullest <= 2 * samples.size and numpy.all(numpy.diff(panel) >= 0):
        slot = numpy.arange(samples.size) - (numpy.cumsum(counts) - counts)[panel]
        blocks = numpy.zeros((half.size, degree, fullest), dtype=dtype)
        blocks[panel, :, slot] = weights
    return Mesh(edges, flat, half, at_points, total, panel, weights, blocks, slot, samples, dense)


def bare_mesh(edges, degree=DEGREE, dtype=float):
    """The Mesh on `edges` without samples (to integrate, and to evaluate anywhere): built once for
    each set of edges, degree and precision, and shared read-only by every scene of that length."""
    return _bare_mesh(numpy.asarray(edges, dtype=float).tobytes(), degree, numpy.dtype(dtype).str)


@lru_cache(maxsize=64)
def _bare_mesh(edges, degree, dtype):
    grid = mesh(numpy.frombuffer(edges, dtype=float).copy(), (), degree, numpy.dtype(dtype))
    for array in (grid.edges, grid.points, grid.half):
        array.flags.writeable = False
    return grid


def aligned(edges, samples):
    """Samples per panel when the panels are equal and the samples equally spaced from edges[0] to
    edges[-1], the same number in every panel (the first at its left end; the last sample is the end):
    then every panel's samples sit at the same points of [-1, 1]. Else None. "Equal" is to a few
    units of rounding of the length: what is left is measured with the rest (extended_error)."""
    panels, count = edges.size - 1, samples.size
    if count < 2 or panels < 1 or (count - 1) % panels or samples[0] != edges[0] or samples[-1] != edges[-1]:
        return None
    slack = 4 * EPS * max(abs(float(edges[0])), abs(float(edges[-1])))
    if numpy.abs(edges - numpy.linspace(edges[0], edges[-1], panels + 1)).max() > slack:
        return None
    if numpy.abs(samples - numpy.linspace(edges[0], edges[-1], count)).max() > slack:
        return None
    return (count - 1) // panels


def fraction_weights(degree, numerators, denominator, dtype=numpy.dtype(float)):
    """(degree, len(numerators)): values at a panel's points -> their antiderivative from the panel's
    left end at x = -1 + 2 k / denominator for each integer k of `numerators`, per unit half width,
    in `dtype`; built in extended precision where there is one, rounded once. Read-only: one map
    shared by every panel of every mesh that asks for those points (kept by the numerators' bytes:
    a tuple of hundreds of numpy integers took 0.3 ms to hash and compare)."""
    return _fraction_map(True, degree, _key(numerators), denominator, numpy.dtype(dtype))


def fraction_values(degree, numerators, denominator, dtype=numpy.dtype(float)):
    """(degree, len(numerators)): values at a panel's points -> the interpolant's values at
    x = -1 + 2 k / denominator (as fraction_weights, without integrating)."""
    return _fraction_map(False, degree, _key(numerators), denominator, numpy.dtype(dtype))


def _key(numerators):
    return numpy.asarray(numerators, dtype=numpy.int64).reshape(-1).tobytes()


@lru_cache(maxsize=512)
def _fraction_map(integrated, degree, numerators, denominator, dtype):
    exact = numpy.longdouble if LONG_EPS <= EPS / 100 else float
    x = -1 + 2 * numpy.frombuffer(numerators, dtype=numpy.int64).astype(exact) / exact(denominator)
    if integrated:
        weights = (chebyshev.chebvander(x, degree) @ sample_rule(degree, exact)[3]).T.astype(dtype)
    else:
        weights = (rule(degree, exact)[1] @ chebyshev.chebvander(x, degree - 1).T).astype(dtype)
    weights.flags.writeable = False
    return weights


def uniform_weights(degree, per_panel):
    """fraction_weights at per_panel equally spaced points from the left end, in float64."""
    return fraction_weights(degree, numpy.arange(per_panel), per_panel)


def at_fractions(half, values, offsets, numerators, denominator):
    """The antiderivatives of `values` (components, panels, degree), whose values at the panels' left
    ends are `offsets`, at x = -1 + 2 k / denominator (k in `numerators`) of every panel of half
    widths `half`: (components, panels, points), in the values' precision, by one product."""
    dtype = values.dtype
    found = product(values * half.astype(dtype)[:, None], fraction_weights(values.shape[2], numerators,
                                                                            denominator, dtype))
    found += offsets[:, :, None]
    return found


def antiderivative_at(grid, values, offsets, points):
    """The antiderivatives of `values` (components, panels, degree) on the grid's panels, whose values
    at the panels' left ends are `offsets`, at any points (flattened): (components, points). From each
    panel's Chebyshev coefficients, in the values' precision, CHUNK points at a time: for one
    evaluation, cheaper than building the per-sample maps of a Mesh."""
    dtype, edges = values.dtype, grid.edges
    points = numpy.asarray(points, dtype=float).reshape(-1)
    coefficients = product(values, sample_rule(grid.degree, dtype)[3].T) * grid.half.astype(dtype)[:, None]
    found = numpy.empty((values.shape[0], points.size), dtype=dtype)
    for first in range(0, points.size, CHUNK):
        chunk = points[first:first + CHUNK]
        panel = numpy.clip(numpy.searchsorted(edges, chunk, side="right") - 1, 0, grid.panels - 1)
        lo, hi = edges[:-1].astype(dtype)[panel], edges[1:].astype(dtype)[panel]
        x = numpy.clip((2 * chunk.astype(dtype) - lo - hi) / (hi - lo), -1, 1)
        basis = chebyshev.chebvander(x, grid.degree)
        found[:, first:first + CHUNK] = offsets[:, panel] + numpy.einsum("sk,csk->cs", basis, coefficients[:, panel, :])
    return found


@lru_cache(maxsize=256)
def _kept_dense(half, dtype, degree):
    """_dense for the half widths `half` (their bytes, in `dtype`), built once and read-only: the equal
    meshes of a decision and of every scene of the same length share it."""
    half = numpy.frombuffer(half, dtype=numpy.dtype(dtype))
    dense = _dense(half, _at_points_and_end(degree, numpy.dtype(dtype)))
    dense.flags.writeable = False
    return dense


def _dense(half, at_points):
    """(points, points + panels + 1): values at all the points -> their antiderivative from 0 at
    the points, at each panel's left end, and at the end. Panel p's whole integral reaches every
    later point, every later left end and the end."""
    degree, panels = at_points.shape[0], half.size
    count = panels * degree
    dense = numpy.zeros((count, count + panels + 1), dtype=at_points.dtype)
    for p in range(panels):
        rows = slice(p * degree, (p + 1) * degree)
        dense[rows, rows] = half[p] * at_points[:, :-1]
        whole = half[p] * at_points[:, -1:]
        dense[rows, (p + 1) * degree:count] = whole
        dense[rows, count + p + 1:] = whole
    return dense


@lru_cache(maxsize=None)
def _at_points_and_end(degree, dtype):
    """(degree, degree + 1): values at a panel's points -> their antiderivative at the points and
    at the panel's end, per unit half width (one matrix product for both)."""
    _, at_points, total, _ = sample_rule(degree, dtype)
    return numpy.hstack([at_points, total[:, None]])


def integrate(grid, values, start, points=True, angle=False):
    """Antiderivative from `start` of `values` (components, panels, degree), given at grid.points:
    (at the points (None unless `points`), the value at each panel's left end (components, panels),
    at the end). `angle`: the values at the points are reduced modulo 2 pi, from the running sum in
    extended precision, so that their sines and cosines do not inherit the rounding of a large angle."""
    if grid.dense is not None:
        return _integrate_dense(grid, values, start, points, angle)
    scaled = values * grid.half[:, None]
    if points:
        both = product(scaled, grid.at_points)  # (components, panels, degree + 1): at the points, then at the end
        at_points, increments = both[..., :-1], both[..., -1]
    else:
        increments = product(scaled, grid.total)
    extended = grid.half.size > 64 and values.dtype != numpy.longdouble  # many panels: sum in extended precision
    partial = increments.cumsum(axis=1, dtype=numpy.longdouble if extended else None)
    for row, value in enumerate(start):
        if value:  # a row at a time: cheaper than an array of the starts, on the per-call path
            partial[row] += value
    end = partial[:, -1].astype(values.dtype)  # a copy
    partial -= increments
    offsets = partial.astype(values.dtype) if extended else partial
    if not points:
        return None, offsets, end
    base = (partial % TWO_PI[partial.dtype]).astype(values.dtype) if angle else offsets
    at_points += base[:, :, None]
    return at_points, offsets, end


def _integrate_dense(grid, values, start, points, angle):
    """`integrate` on a mesh of few panels: one product with grid.dense (the sums in the values'
    precision; the angle reduced at the points)."""
    components, panels, degree = values.shape
    count = panels * degree
    dense = grid.dense if points else grid.dense[:, count:]
    found = product(values.reshape(components, count), dense)
    for row, value in enumerate(start):
        if value:
            found[row] += value
    at_points = None
    if points:
        at_points = found[:, :count].reshape(components, panels, degree)
        if angle:
            at_points %= TWO_PI[found.dtype]
    return at_points, found[:, -panels - 1:-1], found[:, -1].copy()


def at_samples(grid, values, offsets, out=None):
    """The antiderivatives of `values` (components, panels, degree), whose values at the panels'
    left ends are `offsets`, at the grid's samples: (components, samples), written into `out` if given."""
    components = values.shape[0]
    out = numpy.empty((components, grid.sample_count), dtype=values.dtype) if out is None else out
    if grid.layout is not None:
        return _at_aligned_samples(grid, values, offsets, out)
    if grid.weights is None:
        for first in range(0, grid.samples.size, CHUNK):
            chunk = mesh(grid.edges, grid.samples[first:first + CHUNK], grid.degree, grid.points.dtype)
            at_samples(chunk, values, offsets, out[:, first:first + CHUNK])
        return out
    if grid.blocks is None:
        numpy.einsum("csk,sk->cs", values[:, grid.sample_panel, :], grid.weights, out=out)
        out += offsets.take(grid.sample_panel, axis=1)
        return out
    if components not in grid._where:
        where = (grid.sample_panel * components)[None, :] + numpy.arange(components)[:, None]
        grid._where[components] = where * grid.blocks.shape[2] + grid.slot
    products = product(values.transpose(1, 0, 2), grid.blocks)  # (panels, components, fullest)
    products += offsets.T[:, :, None]  # each panel's left-end value, before the samples are gathered
    return products.reshape(-1).take(grid._where[components], out=out)


def _at_aligned_samples(grid, values, offsets, out):
    """at_samples on an aligned mesh (see `aligned`): one product with the shared map, then the
    left ends added; the last sample is the end of the last panel."""
    components, panels, degree = values.shape
    scaled = values * grid.half[:, None]
    products = product(scaled, grid.layout)  # (components, panels, per panel)
    products += offsets[:, :, None]
    out[:, :-1] = products.reshape(components, -1)
    out[:, -1] = offsets[:, -1] + scaled[:, -1, :] @ grid.total
    return out
