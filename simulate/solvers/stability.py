"""The clamped conjugate-point test on the Jacobi equations Y' = A(s) Y (jac_frenet, jac_straight).

The rod is clamped at s = 0: the kinematic half of Y (w, delta x) starts at 0 and the static half
(delta F, delta M) at each unit vector, which gives a fundamental matrix Phi (d x d/2). A conjugate
point is an s > 0 where its kinematic block J = P Phi is singular; the first one in (0, L] is the
critical length (B, C > 0, the Legendre condition of jac_legendre, is proved before this runs).

- Units: Y is rescaled by its dimensions (w by 1, delta x by a length l, delta F by beta / l^2, delta M
  by beta / l, beta the stiffness that couples w' to delta M), a diagonal similarity that leaves every
  conjugate point where it is; l is the one, on a grid of powers of 2^(1/4) times L, that makes
  ||A|| smallest. A change of units of length, force and stiffness then changes nothing but s, so
  the step count is the same in every unit system.
- Phi is integrated by sixth-order Magnus steps and its columns are re-orthonormalised (QR) after
  every few steps: that keeps the column space, on which singularity depends, and its conditioning.
  A mesh resolves A when h times the change of A over each step (its Legendre moments) is at most
  RESOLVED; a mesh that does not is refined, and refused when resolving it needs more than the step
  budget (a stiffness that varies faster than the budget resolves is never "stable").
- The measure det(J) / sqrt(det(Phi^T Phi)) vanishes exactly at the conjugate points; it changes sign
  at a simple one and only touches zero at a double one (symmetric equilibria), so roots are located
  from the pencil J + t J' (J' = P A Phi) at every node, not from sign changes, and refined by Newton
  steps on that pencil, safeguarded by bisection on the sign of the pencil's step once a root is
  bracketed (two conjugate points a hair apart, a nearly symmetric equilibrium, stall plain Newton).
- The critical length is computed on two meshes (n and 2n steps); the finer value is reported with
  the estimate |difference| / 31 (twice the asymptotic error of a sixth-order method), plus
  sqrt(steps) eps s for the rounding of the steps and what Newton's last step or the bracket leaves.
  A conjugate point is in (0, L] when it is at most L; when it is within its estimate of L the
  verdict is reported with a warning that it is within the error.
- Budgets: each mesh marches at most MAX_STEPS steps, and the meshes double, so one test costs at
  most 2 MAX_STEPS steps (plus the whole-rod measure, FIGURE_STEPS more); beyond that it ends in a
  warning (target not met, measure cut) or a refusal (`Refused`) that names the budget.
- A straight rod keeps delta x . t and delta F . t constant (jac_straight), so J is singular at
  every s on the full system; the straight rods (the family says which) are decided on the ten
  unknowns left.
"""
import math
from dataclasses import dataclass, field

import numpy

from generated import numpy_kernels as kernels

from .magnus import GAUSS3, expm, magnus6, transported

BLOCK, SUBCHUNK = 64, 8  # steps per evaluation of A, steps between re-orthonormalisations
STEP_NORM = 0.5  # first mesh: h ||A|| at most this (A nondimensionalised)
RESOLVED = 0.05  # every step: h (||A(c) - A(a)|| + ||A(a) - 2 A(b) + A(c)||) at most this (Gauss points a < b < c)
RELATIVE_TARGET = 1e-10
MAX_STEPS = 1 << 17  # steps one mesh may march
FIGURE_STEPS = 1 << 15  # steps the measure over the whole rod (for `figure`) may march
NEWTON_ITERATIONS = 60
ROUNDING = 2.3e-16  # float64 unit roundoff, rounded up
PROBE = 257  # points of [0, L] where A is sampled to choose the units and the first mesh
LENGTH_GRID = numpy.arange(-160, 17) / 4  # log2 of the candidate length units, over L
BALANCE = 1.25  # the unit chosen is the shortest whose ||A|| is within this factor of the least


class Refused(Exception):
    """The test cannot be decided within its budget; `at` is where the mesh gave out (None: everywhere)."""

    def __init__(self, reason, at=None):
        super().__init__(reason)
        self.reason, self.at = reason, at


@dataclass
class Stability:
    critical_length: float  # None when no conjugate point lies in (0, L]
    error: float
    steps: int
    nodes: numpy.ndarray = None  # the measure on the finest mesh, when the whole rod was integrated
    measure: numpy.ndarray = None
    conjugate_points: list = field(default_factory=list)
    note: str = ""  # a budget that was reached
    within_error: str = ""  # the first conjugate point is within its estimate of L: the verdict may go either way
    root: float = None  # the first conjugate point found, also when it lies past L (within half a step)
    evaluations: int = 0  # of A, three per step marched, over every mesh


def jacobi_matrix(scene, fields):
    """A(points) in the Frenet frame, (n, d, d), from the family's fields and the generated kernels."""
    B, C, M3 = fields.bending, scene.twisting, scene.torsional_moment

    def matrix(x):
        kF, tau = fields.curvature(x), fields.torsion(x)
        normal = kernels.force_normal(B(x), B(x, 1), kF, fields.curvature_d1(x))
        binormal = kernels.force_binormal(B(x), kF, tau, M3)
        if fields.straight:
            return kernels.jacobi_matrix_straight(B(x), C(x), tau, normal, binormal, fields.tension(x), M3)
        return kernels.jacobi_matrix(B(x), C(x), kF, tau, normal, binormal, fields.tension(x), M3)

    return matrix


def _blocks(size):
    """Which of w, delta x, delta F, delta M each unknown is: twelve, or ten without the axial pair (jac_straight)."""
    counts = (3, 3, 3, 3) if size == 12 else (3, 2, 2, 3)
    return numpy.repeat(numpy.arange(4), counts)


def _norms(matrices):
    return numpy.max(numpy.sum(numpy.abs(matrices), axis=-1), axis=-1)  # row-sum norm of each


def _grouped_row_sums(probe, blocks, kinds=4):
    """The row sums of |A| over each block of columns, grouped by the block of their row: (blocks of rows,
    points x rows of the block, blocks of columns), rows of zeros where a block has fewer rows."""
    magnitudes = numpy.abs(probe)
    summed = numpy.stack([magnitudes[:, :, blocks == b].sum(axis=-1) for b in range(kinds)], axis=-1)
    widest = max(int(numpy.sum(blocks == b)) for b in range(kinds))
    grouped = numpy.zeros((kinds, summed.shape[0] * widest, kinds))  # zero rows: the sums are >= 0
    for b in range(kinds):
        of_block = summed[:, blocks == b].reshape(-1, kinds)
        grouped[b, :of_block.shape[0]] = of_block
    return grouped


def _worst_norms(grouped, per_block):
    """||D^-1 A D|| (row sums, the largest over the probe) for each unit of `per_block` (units, 4).

    The row sums of |D^-1 A D| are sum_j |A_ij| d_j / d_i, with d_j one value per block of unknowns:
    sum over blocks b of (sum_{j in b} |A_ij|) d_b / d_i (`grouped`). d_i is one value per block of rows
    too, and dividing by it commutes with the max (correctly rounded division is monotone): the largest
    row sum of each block of rows, then divided by that block's d.
    """
    rows = per_block @ grouped.transpose(0, 2, 1)  # (blocks of rows, units, points x rows of the block)
    return (rows.max(axis=2) / per_block.T).max(axis=0)


def _chosen_unit(norm_of, count, stride=8):
    """(index, norm) of the unit chosen among `count` candidates, norm_of(indices) giving their norms: the
    first whose norm is within BALANCE of the least.

    Each row sum is a sum of powers of the unit with positive coefficients, convex in its logarithm, and
    so is their largest: on the grid of logarithms the norm does not increase up to its least and does
    not decrease after it. The least is then within a stride of the least of every stride-th, and the first
    within BALANCE of it within a stride after the last of those before it that is not: only these
    windows are evaluated in full.
    """
    known = {}

    def at(indices):
        fresh = [i for i in indices if i not in known]
        if fresh:
            known.update(zip(fresh, (float(v) for v in norm_of(numpy.array(fresh)))))
        return [known[i] for i in indices]

    coarse = sorted(set(range(0, count, stride)) | {count - 1})
    j = int(numpy.argmin(at(coarse)))
    window = list(range(coarse[max(j - 1, 0)], coarse[min(j + 1, len(coarse) - 1)] + 1))
    lowest = window[int(numpy.argmin(at(window)))]
    least = known[lowest]
    failing = [c for c in coarse if c < lowest and known[c] > BALANCE * least]
    if not failing:
        start, end = 0, 0 if known[0] <= BALANCE * least else lowest
    else:
        start, end = failing[-1] + 1, min([c for c in coarse if c > failing[-1]] + [lowest])
    window = list(range(start, end + 1))
    index = window[int(numpy.argmax(numpy.array(at(window)) <= BALANCE * least))]
    return index, known[index]


def balanced(matrix, length):
    """(A in dimensionless unknowns, max ||A|| over [0, L]): Y scaled by (1, l, beta / l^2, beta / l) per block."""
    probe = matrix(numpy.linspace(0.0, length, PROBE))
    blocks = _blocks(probe.shape[-1])
    coupling = numpy.max(numpy.abs(probe[:, blocks == 0][:, :, blocks == 3]))  # w' = delta M / B, delta M / C
    stiffness = 1.0 / coupling
    units = length * 2.0 ** LENGTH_GRID
    per_block = numpy.stack([numpy.ones_like(units), units, stiffness / units ** 2, stiffness / units], axis=1)  # (units, 4)
    scales = per_block[:, blocks]
    grouped = _grouped_row_sums(probe, blocks, per_block.shape[1])
    # ||A|| is often flat towards long units (no force: only 1/l terms fall off); the shortest unit within
    # BALANCE of the least norm keeps the scaled unknowns of comparable size, and Phi well conditioned
    best, norm = _chosen_unit(lambda indices: _worst_norms(grouped, per_block[indices]), units.size)
    ratio = scales[best][None, :] / scales[best][:, None]  # (D^-1 A D)_ij = A_ij d_j / d_i
    return (lambda points: matrix(points) * ratio), norm


def _orthonormal(phi):
    q, r = numpy.linalg.qr(phi)
    signs = numpy.sign(numpy.diagonal(r, axis1=-2, axis2=-1))
    return q * signs[..., None, :]  # R with a positive diagonal: the basis moves continuously


def _measure(phi, half):
    return numpy.linalg.det(phi[..., :half, :]) / numpy.sqrt(numpy.linalg.det(numpy.swapaxes(phi, -1, -2) @ phi))


@dataclass
class _Run:
    nodes: numpy.ndarray
    bases: numpy.ndarray
    roots: list  # (root, uncertainty), sorted
    h: float
    complete: bool  # the march reached L
    unresolved_at: float = None  # where a step did not resolve A (the march ended there)


def _march(matrix, length, steps, stop_after_first, budget=None, expected=None):
    """Bases of the clamped solutions at the nodes, and the conjugate points found (those up to L + h/2).

    Propagators come BLOCK steps at a time; within a block Phi is carried by prefix products over
    SUBCHUNK steps and re-orthonormalised at the end of each (singularity and the pencil depend
    only on the column space). With stop_after_first the march ends with the block in which the
    first root is confirmed; it ends at the budget, or at a step that does not resolve A.
    `expected`: where the first root is expected (a coarser mesh's), so that the first block ends a
    SUBCHUNK past it, not a whole BLOCK (the blocks start at multiples of SUBCHUNK all the same: the
    re-orthonormalisations, and so the bases, are those of BLOCK-sized blocks).
    """
    h = length / steps
    marched = min(steps, MAX_STEPS if budget is None else budget)
    bases = phi = before = None
    roots, done, unresolved = [], 0, None
    first_block = BLOCK if expected is None else min(BLOCK, SUBCHUNK * (math.ceil(expected / h / SUBCHUNK) + 1))
    for first in [0, *range(first_block, marched, BLOCK)]:
        count = min(first_block if first == 0 else BLOCK, marched - first)
        starts = (first + numpy.arange(count)) * h
        # A at the three Gauss points of each step and at the block's nodes (for the pencil), in one call
        points = numpy.concatenate([(starts[:, None] + h * GAUSS3).reshape(-1), numpy.arange(first, first + count + 1) * h])
        evaluated = matrix(points)
        size = evaluated.shape[-1]
        values, at_nodes = evaluated[:3 * count].reshape(count, 3, size, size), evaluated[3 * count:]
        if bases is None:
            half = size // 2
            bases = numpy.empty((marched + 1, size, half))
            phi = bases[0] = numpy.vstack([numpy.zeros((half, half)), numpy.eye(half)])
        variation = h * (_norms(values[:, 2] - values[:, 0]) + _norms(values[:, 2] - 2 * values[:, 1] + values[:, 0]))
        if not numpy.all(variation <= RESOLVED):
            unresolved = float(starts[numpy.argmax(~(variation <= RESOLVED))])
            break
        propagators = expm(magnus6(values, h))
        for start in range(0, count, SUBCHUNK):
            carried = transported(propagators[start:start + SUBCHUNK], phi)
            bases[first + start + 1:first + start + 1 + carried.shape[0]] = carried
            phi = _orthonormal(carried[-1])
        done = first + count
        nodes = numpy.arange(done + 1) * h
        fresh = slice(max(first - 1, 0), None)  # the block's nodes and the one before it
        at_fresh = at_nodes if before is None else numpy.concatenate([before[None], at_nodes])
        found = _roots(matrix, nodes, bases[:done + 1], h, half, length + h / 2, fresh, stop_after_first, at_fresh)
        roots += [r for r in found if all(abs(r[0] - q[0]) > 1e-9 * r[0] for q in roots)]
        if stop_after_first and roots:
            break
        before = at_nodes[-2]  # A at the node before the next block's first
    nodes = numpy.arange(done + 1) * h
    return _Run(nodes, bases[:done + 1], sorted(roots), h, unresolved is None and done == steps, unresolved)


SHIFT = 0.1  # the pencil is solved as J + mu (J' - sigma J), sigma = SHIFT / s, t = mu / (1 - sigma mu)


def _pencil(kinematic, rate, at):
    """The t (complex) with J + t J' singular, for each of a stack: (n, half), nan where it cannot be solved.

    J' alone may be singular at a root of J (a straight rod under a push: Euler's two planes), so the
    pencil is shifted: J' - sigma J is regular there, and t = mu / (1 - sigma mu) maps its eigenvalues back.
    """
    sigma = (SHIFT / numpy.maximum(at, 1e-300))[:, None, None]  # J ~ s J': the shift is a tenth of J' at a root of J
    shifted = rate - sigma * kinematic
    steps = numpy.full(kinematic.shape[:2], numpy.nan, dtype=complex)
    usable = numpy.abs(numpy.linalg.det(shifted)) > 1e-300
    if usable.any():
        mu = -numpy.linalg.eigvals(numpy.linalg.solve(shifted[usable], kinematic[usable]))
        with numpy.errstate(divide="ignore", invalid="ignore"):
            steps[usable] = mu / (1 - sigma[usable, :, 0] * mu)
    return steps


def _pencil_steps(matrix, at, phi, half, a=None):
    """The pencil's t at each node: (n, half); `a`: A at the nodes, when it is known."""
    a = matrix(at) if a is None else a
    return _pencil(phi[:, :half, :], (a @ phi)[:, :half, :], at)


def _candidates(matrix, nodes, bases, h, half, where=slice(None), at_nodes=None):
    """Points (s > 0) where the pencil of a node puts a root within one step of it.

    Near a double root (a symmetric equilibrium) the pencil's pair is complex, with an imaginary
    part of the order of the distance squared, so near-real pairs count too. A conjugate point
    needs s ||A|| of order one, several first-mesh steps (h ||A|| <= STEP_NORM).
    """
    steps = _pencil_steps(matrix, nodes[where], bases[where], half, at_nodes)
    near = (numpy.abs(steps.real) <= h) & (numpy.abs(steps.imag) <= 0.3 * numpy.abs(steps))
    roots = sorted(float(r) for r in (nodes[where][:, None] + steps.real)[near] if r > 2 * h)
    # the clamped end is a zero of high order: candidates within two steps of it are that zero;
    # a complex pair and neighbouring nodes predict one root several times
    return [r for i, r in enumerate(roots) if i == 0 or r - roots[i - 1] > 1e-3 * h]


def _basis_and_pencil(matrix, nodes, bases, h, points, half):
    """The pencil steps at any points, (n, half): Phi at each taken by one Magnus step from the node below it
    (one call of A for all of them)."""
    points = numpy.asarray(points, dtype=float)
    k = numpy.clip(numpy.floor(points / h).astype(int), 0, nodes.size - 1)
    steps = points - nodes[k]
    values = matrix(numpy.concatenate([nodes[k][:, None] + steps[:, None] * GAUSS3, points[:, None]], axis=1).reshape(-1))
    values = values.reshape(points.size, 4, *values.shape[1:])
    phi = bases[k]
    moved = steps != 0
    if moved.any():
        phi[moved] = expm(magnus6(values[moved, :3], steps[moved][:, None, None])) @ phi[moved]
    return _pencil(phi[:, :half], (values[:, 3] @ phi)[:, :half], points)


def _nearest(steps):
    """The pencil's nearest predicted step among `steps` (complex), or None."""
    steps = steps[numpy.isfinite(steps)]
    return steps[numpy.argmin(numpy.abs(steps))] if steps.size else None


def _nearest_step(matrix, nodes, bases, h, point, half):
    """The pencil's nearest predicted step from `point` (complex), or None."""
    return _nearest(_basis_and_pencil(matrix, nodes, bases, h, [point], half)[0])


def _refine(matrix, nodes, bases, h, guess, half, first_step=None):
    """(root, uncertainty) from `guess` by Newton steps on the pencil, or None when they leave its neighbourhood or
    settle where the pencil's nearest pair stays complex (the measure comes close to zero but misses it).

    The sign of the predicted step says on which side the root is; once Newton has been on both sides
    and stops halving its step (two roots a hair apart pull it to and fro), the bracket is bisected.
    `first_step`: the nearest step at the guess, when it is known (a list of one: None there is no step).
    """
    point, below, above, last = guess, None, None, math.inf
    for iteration in range(NEWTON_ITERATIONS):
        if iteration == 0 and first_step is not None:
            step = first_step[0]
        else:
            step = _nearest_step(matrix, nodes, bases, h, point, half)
        if step is None:
            return None
        if abs(step) <= 1e-13 * point:  # a pair that rounding leaves complex counts here
            return point + step.real, abs(step)  # Newton converges quadratically: the error is of order step^2
        if abs(step.imag) > 0.3 * abs(step):
            return None  # the nearest pair stays complex: the measure comes close to zero but misses it
        step = step.real
        if step > 0 and (above is None or point < above):
            below = point if below is None else max(below, point)
        elif step < 0 and (below is None or point > below):
            above = point if above is None else min(above, point)
        bracketed = below is not None and above is not None and below < above
        if bracketed and above - below <= 1e-14 * point:
            return (below + above) / 2, above - below
        following = point + step
        if bracketed and (not below < following < above or abs(step) > 0.5 * last):
            following = (below + above) / 2
        last, point = abs(step), following
        if abs(point - guess) > 2 * h or point <= 0:
            return None
    return None


def _roots(matrix, nodes, bases, h, half, limit, where=slice(None), first_only=False, at_nodes=None):
    """The roots refined from the candidates, up to `limit`; `first_only`: only those that may be the first.

    With first_only, once a root r is found a candidate at or beyond r is not refined: the pencil's
    nearest step from there points to the nearest root, r or one past it (near a pair of roots a hair
    apart det J is locally a quadratic, and Newton from beyond both goes monotonically to the larger),
    so it cannot give a root before r. Neighbouring nodes predict the same root: this spares the repeats.
    The first Newton step of every candidate is taken together (one call of A). `at_nodes`: A at nodes[where].
    """
    found = []
    guesses = _candidates(matrix, nodes, bases, h, half, where, at_nodes)
    firsts = [_nearest(steps) for steps in _basis_and_pencil(matrix, nodes, bases, h, guesses, half)] if guesses else []
    for guess, first_step in zip(guesses, firsts):
        if first_only and found and guess >= found[0][0]:
            continue
        root = _refine(matrix, nodes, bases, h, guess, half, [first_step])
        if root is not None and root[0] <= limit and all(abs(root[0] - r[0]) > 1e-9 * root[0] for r in found):
            found.append(root)
            found.sort()
    return found


def _first(run, limit):
    """The first (root, uncertainty) of a run up to `limit`, or None."""
    return next((r for r in run.roots if r[0] <= limit), None)


def _unresolved(at, steps, length):
    return Refused(f"A(s) changes by more than {RESOLVED:g} within a step near s = {at:.6g} even on {steps} steps "
                   f"(h = {length / steps:.3g}); resolving it needs more than the step budget of {MAX_STEPS} steps", at)


def critical_length(matrix, length, whole_rod=False, target=RELATIVE_TARGET, refinement=1):
    """The first conjugate point in (0, L] of the clamped Jacobi system, refined until its estimate meets target.

    `refinement` multiplies the first mesh (finer references for benchmarks, coarser ones for tests).
    Raises Refused when a budget leaves the verdict undecided.
    """
    scaled, norm = balanced(matrix, length)
    steps = max(16, math.ceil(refinement * length * norm / STEP_NORM))
    previous, note, evaluations = None, "", 0
    while True:
        expected = None if previous is None else _first(previous, length + previous.h / 2)
        run = _march(scaled, length, steps, stop_after_first=True, expected=None if expected is None else expected[0])
        evaluations += 3 * (run.nodes.size - 1)
        if run.unresolved_at is not None:
            if 2 * run.unresolved_at / run.h > MAX_STEPS:
                raise _unresolved(run.unresolved_at, steps, length)
            previous, steps = None, 2 * steps
            continue
        limit = length + run.h / 2
        first = _first(run, limit)
        if first is None and not run.complete:
            raise Refused(f"no conjugate point in (0, {run.nodes[-1]:.6g}], but the rest of [0, {length:g}] needs more "
                          f"than the step budget of {MAX_STEPS} steps ({steps} steps over the rod)")
        if previous is not None:
            before = _first(previous, limit)
            if (first is None) == (before is None):
                if first is None:
                    stable = Stability(None, 0.0, steps, evaluations=evaluations)
                    return _whole_rod(scaled, length, steps, stable) if whole_rod else stable
                marched = first[0] / run.h
                # truncation (the sixth-order Richardson estimate, doubled), a random walk of rounding over the
                # steps, and what the root finder leaves
                error = abs(first[0] - before[0]) / 31 + ROUNDING * marched ** 0.5 * first[0] + first[1]
                if error <= target * first[0] or 2 * marched > MAX_STEPS:
                    if error > target * first[0]:
                        note = f"the step budget of {MAX_STEPS} steps was reached"
                    break
            elif 2 * (run.nodes[-1] / run.h) > MAX_STEPS:
                raise Refused(f"the meshes of {steps // 2} and {steps} steps disagree on whether a conjugate point lies "
                              f"in (0, {length:g}], and a finer one needs more than the step budget of {MAX_STEPS} steps")
        elif 2 * (run.nodes[-1] / run.h) > MAX_STEPS:
            raise Refused(f"a second mesh for the error estimate needs more than the step budget of {MAX_STEPS} steps")
        previous, steps = run, 2 * steps
    result = _decided(Stability(None, error, steps, note=note, root=first[0], evaluations=evaluations), length)
    if whole_rod:
        _whole_rod(scaled, length, steps, result)
    return result


def _decided(result, length):
    """The verdict from the first conjugate point and its estimate: in (0, L] when it is at most L, with a
    warning when it is within its estimate of L."""
    root, error = result.root, result.error
    result.critical_length = root if root is not None and root <= length else None
    result.within_error = ""
    if root is not None and abs(root - length) <= error:
        result.within_error = (f"the first conjugate point {root:.15g} is within its error estimate {error:.3g} of "
                               f"L = {length:.15g}: the verdict clamped_stable = {root > length} is within the error")
    return result


def inherit(found, finer, length, order=4):
    """Add the error of the equilibrium the test ran on: `finer` is the test on it computed on a mesh twice as fine
    by a method of this order; the estimate is twice Richardson's, 2^order / (2^order - 1) |difference|."""
    if (found.root is None) != (finer.root is None):  # the equilibrium's error moves the first root across L
        other = found.root if finer.root is None else finer.root
        found.error = max(found.error, abs(other - length))
        found.within_error = (f"on the equilibrium computed on twice the steps the first conjugate point is {other:.15g}: "
                              f"the verdict clamped_stable = {found.root is None} is within the equilibrium's error")
    elif found.root is not None:
        found.error += 2 * 2 ** order / (2 ** order - 1) * abs(found.root - finer.root) + finer.error
        _decided(found, length)
    return found


def _whole_rod(scaled, length, steps, result):
    """The measure and every conjugate point over [0, L] on the final mesh, cut where a budget ends."""
    run = _march(scaled, length, steps, stop_after_first=False, budget=FIGURE_STEPS)
    result.nodes, result.measure = run.nodes, _measure(run.bases, run.bases.shape[-1])
    result.evaluations += 3 * (run.nodes.size - 1)
    first = result.critical_length
    later = [r for r, _ in run.roots if r <= length and (first is None or r > first * (1 + 1e-9))]
    result.conjugate_points = ([] if first is None else [first]) + later
    if run.unresolved_at is not None:
        result.note = f"the measure is shown on [0, {run.nodes[-1]:.6g}]: A is not resolved past it on {steps} steps"
    elif not run.complete:
        result.note = (f"the measure over [0, {length:g}] needs {steps} steps, above its step budget of {FIGURE_STEPS}: "
                       f"it and the conjugate points are shown on [0, {run.nodes[-1]:.6g}]")
    return result
