"""A geometric integrator of the Frenet-Serret equations (sf1)-(sf3): fourth-order Magnus steps.

The frame Q = [t n b] obeys Q' = Q W(s) with W skew; each step multiplies by the exponential of a
skew matrix (Rodrigues' formula), so Q stays orthonormal to rounding however long the rod.
The position takes Simpson's rule on the tangent at the ends and the middle of each step.
"""
import numpy

SQRT3 = numpy.sqrt(3.0)


def _generator(curvature, torsion):
    """Axis vector w of the skew matrix W with Q' = Q W (body frame t, n, b)."""
    # W = [[0, -k, 0], [k, 0, -tau], [0, tau, 0]]  <->  w = (tau, 0, k) in the (t, n, b) body frame
    return numpy.stack([torsion, numpy.zeros_like(torsion), curvature], axis=-1)


def _rotation(w):
    """exp of the skew matrix of axis w (Rodrigues)."""
    angle = numpy.linalg.norm(w)
    if angle < 1e-300:
        return numpy.eye(3)
    k = w / angle
    K = numpy.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return numpy.eye(3) + numpy.sin(angle) * K + (1 - numpy.cos(angle)) * (K @ K)


def _half_step_rotations(curvature, torsion, s0, h):
    """Magnus (order 4) rotation over [s0, s0 + h] with the Gauss-Legendre points."""
    nodes = s0 + h * (0.5 + numpy.array([-1, 1]) * SQRT3 / 6)
    w1, w2 = _generator(curvature(nodes), torsion(nodes))
    return h / 2 * (w1 + w2) + SQRT3 * h * h / 12 * numpy.cross(w2, w1)


def integrate(curvature, torsion, length, steps, frame, position):
    """Frames and positions at steps + 1 evenly spaced points; frame = 3x3 with columns t, n, b."""
    h = length / steps
    Q = numpy.array(frame, dtype=float)
    x = numpy.array(position, dtype=float)
    frames, positions = [Q.copy()], [x.copy()]
    for step in range(steps):
        s0 = step * h
        middle = Q @ _rotation(_half_step_rotations(curvature, torsion, s0, h / 2))
        end = middle @ _rotation(_half_step_rotations(curvature, torsion, s0 + h / 2, h / 2))
        x = x + h / 6 * (Q[:, 0] + 4 * middle[:, 0] + end[:, 0])
        Q = end
        frames.append(Q.copy())
        positions.append(x.copy())
    return numpy.array(frames), numpy.array(positions)
