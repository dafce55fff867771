"""The inhomogeneous elastica forward (elastica_angle) and the stiffness that makes a curve one (inverse_*).

Forward: theta' = v / B, v' = F_x sin(theta) - F_y cos(theta) (the generated kernel), X' = cos(theta),
Y' = sin(theta), with F = (F_x, F_y) along the start's tangent and normal, by classical
Runge-Kutta steps on a uniform mesh that holds the samples; the mesh is doubled until the
Richardson estimate |x_h - x_{h/2}| / 15 of the position meets the tolerance. Between nodes the
state is a cubic Hermite interpolant whose slopes are the right-hand side itself.

Backwards: for a target curvature k_F(s) > 0 the moment v = B k_F is v0 + F_x Y - F_y X
(inverse_stiffness), a three-parameter family; the position (X, Y) of the target comes from the
toolkit's adaptive spectral integrals of theta' = k_F.
"""
import math
import warnings
from dataclasses import dataclass

import numpy

from generated import numpy_kernels as kernels

from ..scene.rounding import UNIT

MAX_STEPS = 1 << 20
FIRST_STEP = 0.05  # h max|theta'| of the first mesh


@dataclass
class Path:
    """A forward solution on its mesh; callable pieces for any s in [0, L]."""
    nodes: numpy.ndarray
    state: numpy.ndarray  # (4, n): theta, v, X, Y
    rates: numpy.ndarray  # (4, n): their derivatives at the nodes
    error: float
    steps: int
    converged: bool
    note: str = ""

    def _hermite(self, row, s):
        s = numpy.asarray(s, dtype=float)
        h = self.nodes[1] - self.nodes[0]
        k = numpy.clip(numpy.floor(s / h).astype(int), 0, self.nodes.size - 2)
        t = (s - self.nodes[k]) / h
        y0, y1 = self.state[row, k], self.state[row, k + 1]
        d0, d1 = self.rates[row, k] * h, self.rates[row, k + 1] * h
        return ((2 * t ** 3 - 3 * t ** 2 + 1) * y0 + (t ** 3 - 2 * t ** 2 + t) * d0
                + (-2 * t ** 3 + 3 * t ** 2) * y1 + (t ** 3 - t ** 2) * d1)

    def angle(self, s):
        return self._hermite(0, s)

    def moment(self, s):
        return self._hermite(1, s)

    def position(self, s):
        return self._hermite(2, s), self._hermite(3, s)


def _march(stiff, v0, fx, fy, length, steps, sin=math.sin, cos=math.cos, number=float, bias=1.0):
    """Classical RK4 from theta = 0, v = v0 at the origin; the state at every node (4, steps + 1).

    `stiff` holds B at the nodes and the midpoints; `number`, `sin`, `cos` choose the arithmetic
    (float64, or numpy.longdouble with numpy's functions for the extended-precision twin)."""
    h, half, sixth = number(length) / steps, number(length) / steps / 2, number(length) / steps / 6
    fx, fy, v = number(fx), number(fy), number(v0)
    state = numpy.empty((4, steps + 1), dtype=type(v))
    theta, x, y = v * 0, v * 0, v * 0
    state[:, 0] = theta, v, x, y
    for k in range(steps):
        b0, bm, b1 = stiff[2 * k], stiff[2 * k + 1], stiff[2 * k + 2]
        a1, m1 = v / b0, fx * sin(theta) - fy * cos(theta)
        t2, v2 = theta + half * a1, v + half * m1
        a2, m2 = v2 / bm, fx * sin(t2) - fy * cos(t2)
        t3, v3 = theta + half * a2, v + half * m2
        a3, m3 = v3 / bm, fx * sin(t3) - fy * cos(t3)
        t4, v4 = theta + h * a3, v + h * m3
        a4, m4 = v4 / b1, fx * sin(t4) - fy * cos(t4)
        x += sixth * (cos(theta) + 2 * cos(t2) + 2 * cos(t3) + cos(t4))
        y += sixth * (sin(theta) + 2 * sin(t2) + 2 * sin(t3) + sin(t4))
        theta += sixth * (a1 + 2 * a2 + 2 * a3 + a4)
        v += sixth * (m1 + 2 * m2 + 2 * m3 + m4)
        if bias != 1.0:  # a rounding of every step, all one way (the model used without extended precision)
            theta, v, x, y = theta * bias, v * bias, x * bias, y * bias
        state[:, k + 1] = theta, v, x, y
    return state


def _stiffness(bending, length, steps, dtype=float):
    """B at the nodes and the midpoints of `steps` equal steps (extended precision kept when asked)."""
    return numpy.asarray(bending(numpy.arange(2 * steps + 1, dtype=dtype) * (dtype(length) / (2 * steps))), dtype=dtype)


EXTENDED = numpy.finfo(numpy.longdouble).eps < numpy.finfo(float).eps


def _rounding(bending, v0, fx, fy, length, steps, fine):
    """What rounding adds to the float64 march `fine` at its nodes (X, Y): its own rounding, measured
    against the same march in extended precision, plus the conditioning, what the position moves
    when the inputs move by twice their rounding (v0, F, B relative; the march amplifies it near a
    separatrix), measured by a float64 twin (whose own rounding it counts once more). Without
    extended precision a bound stands in for the march's rounding: a twin rounded 2 UNIT one way at every
    step, as if no rounding cancelled another (honest, but loose: tens to hundreds of times near a separatrix)."""
    moved = 1 + 4 * UNIT  # twice the rounding of each input
    stiff = _stiffness(bending, length, steps)
    twin = _march(stiff / moved, v0 * moved, fx * moved, fy * moved, length, steps)
    conditioning = numpy.abs(twin[2:] - fine[2:])
    if not EXTENDED:
        biased = _march(stiff, v0, fx, fy, length, steps, bias=moved)
        return numpy.abs(biased[2:] - fine[2:]) + conditioning
    same = _march(_stiffness(bending, length, steps, numpy.longdouble), v0, fx, fy, length, steps,
                  sin=numpy.sin, cos=numpy.cos, number=numpy.longdouble)
    return numpy.abs(fine[2:] - same[2:]).astype(float) + conditioning


class StepBudget(ValueError):
    """The first mesh the elastica needs is above MAX_STEPS."""


def forward(bending, curvature0, fx, fy, length, tolerance, samples):
    """The elastica from k_F(0) and F, to `tolerance` on the position (the mesh holds the samples).

    The error estimate bounds truncation (twice the Richardson estimate |x_h - x_{h/2}| / 15 of
    RK4) and rounding (_rounding), at every node."""
    b0 = float(bending(numpy.array([0.0]))[0])
    v0 = b0 * curvature0
    # theta' starts at k_F(0) and |F| / B sets the pendulum's rate: h max(...) = FIRST_STEP, in any units
    largest = max(abs(curvature0), math.sqrt(math.hypot(fx, fy) / b0), 1.0 / length)
    per_sample = max(1, math.ceil(length * largest / FIRST_STEP / (samples - 1)))
    if per_sample * (samples - 1) > MAX_STEPS // 2:
        raise StepBudget(f"its first mesh needs {per_sample * (samples - 1)} Runge-Kutta steps (h max(|k_F(0)|, "
                         f"sqrt(|F| / B(0))) = {FIRST_STEP}), above the step budget {MAX_STEPS // 2}")
    steps = per_sample * (samples - 1)
    coarse = _march(_stiffness(bending, length, steps), v0, fx, fy, length, steps)
    while True:
        stiff = _stiffness(bending, length, 2 * steps)
        fine = _march(stiff, v0, fx, fy, length, 2 * steps)
        truncation = 2 * numpy.abs(fine[2:, ::2] - coarse[2:]) / 15
        steps *= 2
        if float(truncation.max()) <= tolerance or 2 * steps > MAX_STEPS:
            break
        coarse = fine
    rounding = _rounding(bending, v0, fx, fy, length, steps, fine)[:, ::2]
    error = float(numpy.max(truncation + rounding))
    nodes = numpy.linspace(0.0, length, steps + 1)
    stiff = stiff[::2]
    rates = numpy.stack([fine[1] / stiff, kernels.elastica_moment_rate(fine[0], fx, fy), numpy.cos(fine[0]), numpy.sin(fine[0])])
    note = ("" if error <= tolerance else f"the step budget ({steps} steps) was reached" if 2 * steps > MAX_STEPS
            else f"rounding: {float(rounding.max()):.3g} of the estimate is rounding and its conditioning, which more steps do not reduce")
    return Path(nodes, fine, rates, error, steps, error <= tolerance, note)


def start_force(bending, curvature):
    """(F_x, F_y) from B, B', B'' and k_F, k_F', k_F'' at s = 0 (inverse_force_x, inverse_force_y)."""
    b, b1, b2 = bending
    k, k1, k2 = curvature
    first = b1 * k + b * k1  # v'(0)
    second = b2 * k + 2 * b1 * k1 + b * k2  # v''(0)
    return (float(kernels.inverse_force_x(curvature_at_0=k, moment_d2_at_0=second)),
            float(kernels.inverse_force_y(moment_d1_at_0=first)))


def design_basis(curvature, positions):
    """The family's three members B = (v0, F_x, F_y) . (1, Y, -X) / k_F at the points: (3, n)."""
    x, y = positions
    one, zero = numpy.ones_like(curvature), numpy.zeros_like(curvature)
    return numpy.stack([kernels.inverse_stiffness(curvature, x, y, zero, zero, one),
                        kernels.inverse_stiffness(curvature, x, y, one, zero, zero),
                        kernels.inverse_stiffness(curvature, x, y, zero, one, zero)])


def closest_to_uniform(basis, weights, value):
    """Coefficients (v0, F_x, F_y) of the member nearest B = value in the weighted least-squares sense."""
    root = numpy.sqrt(weights)
    columns = (basis * root).T
    sizes = numpy.linalg.norm(columns, axis=0)  # v0 and F carry different units: solve in column units
    sizes[sizes == 0] = 1.0
    coefficients, *_ = numpy.linalg.lstsq(columns / sizes, value * root, rcond=None)
    return coefficients / sizes


@dataclass
class Fit:
    """A Chebyshev series through the target's samples, and how far it misses them; `noise` is the
    samples' scatter (the estimated standard deviation) when no fit met the tolerance, else 0."""
    series: object
    residual: float
    degree: int
    noise: float = 0.0

    def __call__(self, points, order=0):
        """Values at `points` (float64; extended precision kept when the points are numpy.longdouble)."""
        dtype = numpy.longdouble if getattr(points, "dtype", None) == numpy.longdouble else float
        points = numpy.asarray(points, dtype=dtype)
        series = self.series.deriv(order) if order else self.series
        return numpy.asarray(series(points), dtype=dtype)


def fit_tolerance(samples, length, tolerance):
    """How close the fit must come to every sample: tolerance / L^2 (a curvature error d moves the end of
    the curve by about d L^2), but not below the samples' own rounding (64 eps max |k_F|)."""
    largest = max(abs(k) for _, k in samples)
    return max(tolerance / length ** 2, 64 * numpy.finfo(float).eps * largest)


def fit_target(samples, length, tolerance):
    """The lowest-degree Chebyshev least-squares fit on [0, L] within `tolerance` of every sample. When
    none is (noisy samples), the fit at the samples' noise level: the degree that minimises the
    generalised cross-validation n RSS / (n - d - 1)^2, which stops before the series chases the noise,
    with the noise estimated as sqrt(RSS / (n - d - 1)) at that degree."""
    s, k = (numpy.array(c, dtype=float) for c in zip(*samples))
    n, top = len(s), min(len(s) // 2, 400)
    if top < 4:
        return _fit(s, k, length, top)
    # every degree from one QR of the highest degree's Vandermonde matrix (its leading columns are the lower degrees)
    vandermonde = numpy.polynomial.chebyshev.chebvander(2.0 * s / length - 1.0, top)
    q, r = numpy.linalg.qr(vandermonde)
    projected = q.T @ k
    best = None  # (score, degree, noise)
    for degree in range(4, top + 1, 2):
        with numpy.errstate(all="ignore"):
            coefficients = numpy.linalg.solve(r[:degree + 1, :degree + 1], projected[:degree + 1])
            misfit = vandermonde[:, :degree + 1] @ coefficients - k
        if float(numpy.max(numpy.abs(misfit))) <= tolerance:
            fit = _fit(s, k, length, degree)
            if fit.residual <= tolerance:
                return fit
        freedom = n - degree - 1
        squares = float(numpy.dot(misfit, misfit))
        score = n * squares / freedom ** 2
        if best is None or score < best[0]:
            best = score, degree, math.sqrt(squares / freedom)
    fit = _fit(s, k, length, best[1])
    fit.noise = best[2]
    return fit


def _fit(s, k, length, degree):
    with warnings.catch_warnings():  # a high degree on few samples is ill-conditioned: its residual says so
        warnings.simplefilter("ignore", numpy.exceptions.RankWarning)
        series = numpy.polynomial.Chebyshev.fit(s, k, degree, domain=[0.0, length])
    return Fit(series, float(numpy.max(numpy.abs(series(s) - k))), degree)
