"""The clamped conjugate-point test on the Jacobi equations Y' = A(s) Y (jac_frenet, jac_straight).

The rod is clamped at s = 0: the kinematic half of Y (w, delta x) starts at 0 and the static half
(delta F, delta M) at each unit vector, which gives a fundamental matrix Phi (d x d/2). A conjugate
point is an s > 0 where its kinematic block J = P Phi is singular; the first one in (0, L] is the
critical length (B, C > 0, the Legendre condition of jac_legendre, is proved before this runs).

- Phi is integrated by sixth-order Magnus steps and its columns are re-orthonormalised (QR) after
  every step: that keeps the column space, on which singularity depends, and its conditioning.
- The measure det(J) / sqrt(det(Phi^T Phi)) is continuous, lies in [-1, 1] and vanishes exactly
  at the conjugate points; it changes sign at a simple one and only touches zero at a double one
  (symmetric equilibria), so roots are located from the pencil J + t J' (J' = P A Phi) at every
  node, not from sign changes, and refined by Newton steps on that pencil.
- The critical length is computed on two meshes (n and 2n steps); the finer value is reported
  with the estimate |difference| / 31 (twice the asymptotic error of a sixth-order method) plus
  sqrt(2n) eps s for the rounding of the steps, the floor of what can be vouched for.
- A straight rod keeps delta x . t and delta F . t constant (jac_straight), so J is singular at
  every s on the full system; the straight family is decided on the ten unknowns left.
"""
from dataclasses import dataclass, field

import numpy

from generated import numpy_kernels as kernels

from .magnus import GAUSS3, expm, linear_propagators, magnus6, transported

BLOCK, SUBCHUNK = 64, 8  # steps per evaluation of A, steps between re-orthonormalisations
STEP_NORM = 0.5  # first mesh: h ||A|| at most this
RELATIVE_TARGET = 1e-10
MAX_STEPS = 1 << 17
NEWTON_ITERATIONS = 30
ROUNDING = 2.3e-16  # float64 unit roundoff, rounded up


@dataclass
class Stability:
    critical_length: float  # None when no conjugate point lies in (0, L]
    error: float
    steps: int
    nodes: numpy.ndarray = None  # the measure on the finest mesh, when the whole rod was integrated
    measure: numpy.ndarray = None
    conjugate_points: list = field(default_factory=list)
    note: str = ""


def jacobi_matrix(scene, fields):
    """A(points) in the Frenet frame, (n, d, d), from the family's fields and the generated kernels."""
    B, C, M3 = fields.bending, scene.twisting, scene.torsional_moment

    def matrix(x):
        kF, tau = fields.curvature(x), fields.torsion(x)
        normal = kernels.force_normal(B(x), B(x, 1), kF, fields.curvature_d1(x))
        binormal = kernels.force_binormal(B(x), kF, tau, M3)
        if scene.family == "straight":
            return kernels.jacobi_matrix_straight(B(x), C(x), tau, normal, binormal, fields.tension(x), M3)
        return kernels.jacobi_matrix(B(x), C(x), kF, tau, normal, binormal, fields.tension(x), M3)

    return matrix


def _orthonormal(phi):
    q, r = numpy.linalg.qr(phi)
    signs = numpy.sign(numpy.diagonal(r, axis1=-2, axis2=-1))
    return q * signs[..., None, :]  # R with a positive diagonal: the basis moves continuously


def _measure(phi, half):
    return numpy.linalg.det(phi[..., :half, :]) / numpy.sqrt(numpy.linalg.det(numpy.swapaxes(phi, -1, -2) @ phi))


def _march(matrix, length, steps, stop_after_first):
    """Bases of the clamped solutions at the nodes, and the conjugate points found.

    Propagators come BLOCK steps at a time; within a block Phi is carried by prefix products over
    SUBCHUNK steps and re-orthonormalised at the end of each (singularity and the pencil depend
    only on the column space). With stop_after_first the march ends with the block in which the
    first root is confirmed.
    """
    h = length / steps
    half = matrix(numpy.zeros(1)).shape[-1] // 2
    phi = numpy.vstack([numpy.zeros((half, half)), numpy.eye(half)])
    bases, roots = [phi[None]], []
    for first in range(0, steps, BLOCK):
        propagators = linear_propagators(matrix, (first + numpy.arange(min(BLOCK, steps - first))) * h, h)
        for start in range(0, propagators.shape[0], SUBCHUNK):
            carried = transported(propagators[start:start + SUBCHUNK], phi)
            bases.append(carried)
            phi = _orthonormal(carried[-1])
        done = numpy.concatenate(bases)
        nodes = numpy.arange(done.shape[0]) * h
        fresh = slice(max(first - 1, 0), None)  # the block's nodes and the one before it
        roots += [r for r in _roots(matrix, nodes, done, h, half, length, fresh) if all(abs(r - q) > 1e-9 * r for q in roots)]
        if stop_after_first and roots:
            break
    return nodes, done, sorted(roots)


def _pencil_steps(matrix, at, phi, half):
    """The t (complex) with J(at) + t J'(at) singular, for each node: (n, half), nan where J' is singular."""
    a = matrix(at)
    kinematic, rate = phi[:, :half, :], (a @ phi)[:, :half, :]
    steps = numpy.full((at.size, half), numpy.nan, dtype=complex)
    usable = numpy.abs(numpy.linalg.det(rate)) > 1e-300
    if usable.any():
        steps[usable] = -numpy.linalg.eigvals(numpy.linalg.solve(rate[usable], kinematic[usable]))
    return steps


def _candidates(matrix, nodes, bases, h, half, where=slice(None)):
    """Points (s > 0) where the pencil of a node puts a root within one step of it.

    Near a double root (a symmetric equilibrium) the pencil's pair is complex, with an imaginary
    part of the order of the distance squared, so near-real pairs count too. A conjugate point
    needs s ||A|| of order one, several first-mesh steps (h ||A|| <= STEP_NORM).
    """
    steps = _pencil_steps(matrix, nodes[where], bases[where], half)
    near = (numpy.abs(steps.real) <= h) & (numpy.abs(steps.imag) <= 0.3 * numpy.abs(steps))
    roots = sorted(float(r) for r in (nodes[where][:, None] + steps.real)[near] if r > 2 * h)
    # the clamped end is a zero of high order: candidates within two steps of it are that zero;
    # a complex pair and neighbouring nodes predict one root several times
    return [r for i, r in enumerate(roots) if i == 0 or r - roots[i - 1] > 1e-3 * h]


def _basis_and_pencil(matrix, nodes, bases, h, point, half):
    """The pencil steps at any point, Phi there taken by one Magnus step from the node below it (one call of A)."""
    k = min(max(int(numpy.floor(point / h)), 0), nodes.size - 1)
    step = point - nodes[k]
    values = matrix(numpy.concatenate([nodes[k] + step * GAUSS3, [point]]))
    phi = bases[k] if step == 0 else expm(magnus6(values[None, :3], step))[0] @ bases[k]
    kinematic, rate = phi[:half], (values[3] @ phi)[:half]
    if not abs(numpy.linalg.det(rate)) > 1e-300:
        return numpy.zeros(0, dtype=complex)
    return -numpy.linalg.eigvals(numpy.linalg.solve(rate, kinematic))


def _refine(matrix, nodes, bases, h, guess, half):
    """Newton steps on the pencil from `guess`: the root, or None when they leave its neighbourhood or
    settle where the pencil's nearest pair stays complex (the measure comes close to zero but misses it)."""
    point = guess
    for _ in range(NEWTON_ITERATIONS):
        steps = _basis_and_pencil(matrix, nodes, bases, h, point, half)
        steps = steps[numpy.isfinite(steps)]
        if steps.size == 0:
            return None
        step = steps[numpy.argmin(numpy.abs(steps))]
        if abs(step) <= 1e-13 * max(point, 1.0):
            return point + step.real  # Newton converges quadratically: the error is of order step^2
        if abs(step.imag) > 0.3 * abs(step):
            return None  # the nearest pair stays complex: the measure comes close to zero but misses it
        point += step.real
        if abs(point - guess) > 2 * h or point <= 0:
            return None
    return None


def _roots(matrix, nodes, bases, h, half, length, where=slice(None)):
    found = []
    for guess in _candidates(matrix, nodes, bases, h, half, where):
        root = _refine(matrix, nodes, bases, h, guess, half)
        if root is not None and root <= length * (1 + 1e-12) and all(abs(root - r) > 1e-9 * root for r in found):
            found.append(root)
    return sorted(found)


def _first_steps(matrix, length):
    probe = matrix(numpy.linspace(0.0, length, 257))
    norm = float(numpy.max(numpy.sum(numpy.abs(probe), axis=-1)))
    return max(16, int(numpy.ceil(length * norm / STEP_NORM)))


def critical_length(matrix, length, whole_rod=False, target=RELATIVE_TARGET, refinement=1):
    """The first conjugate point in (0, L] of the clamped Jacobi system, refined until its estimate meets target.

    `refinement` multiplies the first mesh (a finer reference for benchmarks).
    """
    steps = refinement * _first_steps(matrix, length)
    previous = coarse = object()  # nothing computed yet
    while True:
        nodes, bases, roots = _march(matrix, length, steps, stop_after_first=not whole_rod)
        half = bases.shape[-1]
        first = roots[0] if roots else None
        if previous is not coarse:
            if (first is None) == (previous is None):
                # truncation (the sixth-order Richardson estimate, doubled) plus a random walk of rounding over the steps
                error = 0.0 if first is None else abs(first - previous) / 31 + ROUNDING * steps ** 0.5 * first
                if first is None or error <= target * first or 2 * steps > MAX_STEPS:
                    result = Stability(first, error, steps, conjugate_points=roots)
                    if whole_rod:
                        result.nodes, result.measure = nodes, _measure(bases, half)
                    if first is not None and error > target * first:
                        result.note = f"step budget {MAX_STEPS} reached"
                    return result
        previous = first
        steps *= 2
        if steps > MAX_STEPS:
            raise RuntimeError("the conjugate-point search did not settle within the step budget")
