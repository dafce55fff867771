"""A geometric integrator of the Frenet-Serret equations (sf1)-(sf3): fourth-order Magnus steps.

The frame Q = [t n b] obeys Q' = Q W(s) with W skew; each half step multiplies by the exponential
of a skew matrix (Rodrigues' formula), an exact rotation.
The exponentials are computed for all steps at once and multiplied together by a parallel prefix
product, in chunks that bound the memory; each float64 factor is orthogonal only to within its
rounding and thousands of nearly equal factors add that up, so every product takes one polar
(Newton) step back to the orthogonal group. The position
takes Simpson's rule on the tangent at the ends and the middle of each step, summed in extended
precision.
"""
from dataclasses import dataclass

import math

import numpy

SQRT3 = numpy.sqrt(3.0)
CHUNK = 1 << 15  # half steps per chunk


@dataclass
class Path:
    frames: numpy.ndarray  # (steps + 1, 3, 3), columns t, n, b; only the end when not kept
    positions: numpy.ndarray  # (steps + 1, 3)
    orthonormality: float  # max |Q^T Q - I| over every half step
    evaluations: int


def _magnus_vectors(curvature, torsion, starts, h):
    """Order-4 Magnus vectors over [s0, s0 + h] for each s0 (two Gauss-Legendre points)."""
    nodes = (starts[:, None] + h * (0.5 + numpy.array([-1.0, 1.0]) * SQRT3 / 6)).reshape(-1)
    kappa, tau = curvature(nodes), torsion(nodes)
    # Q' = Q W with W = [[0, -k, 0], [k, 0, -tau], [0, tau, 0]]  <->  axis w = (tau, 0, k) in the body frame
    w = numpy.stack([tau, numpy.zeros_like(tau), kappa], axis=-1).reshape(-1, 2, 3)
    return h / 2 * (w[:, 0] + w[:, 1]) + SQRT3 * h * h / 12 * numpy.cross(w[:, 1], w[:, 0])


def _rotations(omega):
    """exp of the skew matrices of the axes omega (n, 3), by Rodrigues' formula."""
    angle = numpy.linalg.norm(omega, axis=1)
    safe = numpy.where(angle > 0, angle, 1.0)
    k = omega / safe[:, None]
    K = numpy.zeros((omega.shape[0], 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    sine, versine = numpy.sin(angle)[:, None, None], (2 * numpy.sin(angle / 2) ** 2)[:, None, None]
    return numpy.eye(3) + sine * K + versine * (K @ K)


def _prefix_products(matrices):
    """P_k = M_0 M_1 ... M_k (Hillis-Steele scan)."""
    products = matrices.copy()
    shift = 1
    while shift < products.shape[0]:
        products[shift:] = products[:-shift] @ products[shift:]
        shift *= 2
    return products


def _polar_step(frames):
    """One Newton step towards the nearest orthogonal matrix: removes the drift the factors' rounding adds."""
    return 1.5 * frames - 0.5 * frames @ (numpy.swapaxes(frames, -1, -2) @ frames)


def integrate(curvature, torsion, length, steps, frame, position, keep=True):
    """Frames and positions at steps + 1 evenly spaced points (only the end point unless keep)."""
    h = length / steps
    Q = numpy.array(frame, dtype=float)
    x = numpy.array(position, dtype=numpy.longdouble)
    frames, positions = [Q[None]], [x.astype(float)[None]]
    worst = float(numpy.max(numpy.abs(Q.T @ Q - numpy.eye(3))))
    for first in range(0, steps, CHUNK // 2):
        count = min(CHUNK // 2, steps - first)
        half_starts = (first + numpy.arange(count)[:, None] + numpy.array([0.0, 0.5])).reshape(-1) * h
        rotations = _rotations(_magnus_vectors(curvature, torsion, half_starts, h / 2))
        chunk = _polar_step(Q @ _prefix_products(rotations))  # frames after each half step
        gram = numpy.einsum("nji,njk->nik", chunk, chunk) - numpy.eye(3)
        worst = max(worst, float(numpy.max(numpy.abs(gram))))
        tangents = chunk[:, :, 0].reshape(count, 2, 3)
        previous = numpy.concatenate([Q[None, :, 0], tangents[:-1, 1]])
        increments = h / 6 * (previous + 4 * tangents[:, 0] + tangents[:, 1])
        walked = x + numpy.cumsum(increments.astype(numpy.longdouble), axis=0)
        if keep:
            frames.append(chunk[1::2])
            positions.append(walked.astype(float))
        Q, x = chunk[-1], walked[-1]
    if not keep:
        frames, positions = [Q[None]], [x.astype(float)[None]]
    return Path(numpy.concatenate(frames), numpy.concatenate(positions), worst, 4 * steps)


# Sixth-order Magnus steps for a linear system Y' = A(s) Y (three Gauss-Legendre points per step)
GAUSS3 = 0.5 + numpy.array([-1.0, 0.0, 1.0]) * numpy.sqrt(15.0) / 10
TAYLOR_DEGREE = 14  # terms of exp(X) for ||X|| <= 1/2: truncation below 1e-19 of ||exp(X)||


def _commutator(x, y):
    return x @ y - y @ x


def expm(matrices):
    """exp of each matrix of a stack (n, d, d): scaling and squaring around a Taylor polynomial."""
    norm = float(numpy.max(numpy.sum(numpy.abs(matrices), axis=-1), initial=0.0))
    squarings = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    x = matrices / 2.0 ** squarings
    identity = numpy.eye(matrices.shape[-1])
    result = identity + x / TAYLOR_DEGREE
    for k in range(TAYLOR_DEGREE - 1, 0, -1):
        result = identity + (x @ result) / k
    for _ in range(squarings):
        result = result @ result
    return result


def linear_propagators(matrix, starts, h):
    """exp(Omega) over [s0, s0 + h] for each s0, Omega the order-6 Magnus expansion of Y' = A(s) Y.

    `matrix(points)` returns A at each point, (n, d, d).
    """
    values = matrix((starts[:, None] + h * GAUSS3).reshape(-1))
    return expm(magnus6(values.reshape(starts.size, 3, *values.shape[1:]), h))


def magnus6(values, h):
    """Order-6 Magnus exponent of each step from A at its three Gauss-Legendre points, (n, 3, d, d).

    Blanes, Casas, Oteo and Ros (2009): alpha_k are the Legendre moments of A over the step.
    """
    a1, a2, a3 = values[:, 0], values[:, 1], values[:, 2]
    alpha1 = h * a2
    alpha2 = numpy.sqrt(15.0) * h / 3 * (a3 - a1)
    alpha3 = 10 * h / 3 * (a3 - 2 * a2 + a1)
    c1 = _commutator(alpha1, alpha2)
    c2 = -_commutator(alpha1, 2 * alpha3 + c1) / 60
    return alpha1 + alpha3 / 12 + _commutator(-20 * alpha1 - alpha3 + c1, alpha2 + c2) / 240


def transported(propagators, start):
    """Y after each step, Y_{k+1} = E_k Y_k from Y_0 = start: (n, d, m), by a prefix product."""
    backwards = _prefix_products(numpy.swapaxes(propagators, -1, -2))  # (E_k ... E_0)^T = E_0^T ... E_k^T
    return numpy.swapaxes(backwards, -1, -2) @ start
