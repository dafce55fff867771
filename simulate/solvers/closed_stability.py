"""The stability of a closed planar rod: the constrained second variation (closed_density_matrix).

A perturbation turns the frame by w; u is w on the Frenet frame (n, b, t), which closes on a closed
planar curve even when the material frame does not (a total twist that is not a whole number of
turns), so u is periodic. The second variation is int z^T H z ds, z = (u, u'), on the u with
int u x t ds = 0 (the linearised closure; the internal force is its multiplier). Its zero modes are
the three rigid rotations u = E(s)^T Omega (E = (n b t) in space) and the spin u = t.

Two methods:
- spectral Rayleigh-Ritz on periodic Fourier modes: H sampled on a uniform grid (the trapezoid rule
  is exact for the modes and spectrally accurate for H), restricted to the admissible perturbations
  L2-orthogonal to the zero modes; the number of modes is doubled until the lowest eigenvalues agree;
- monodromy: the constrained Jacobi equations J u - lambda u = t x mu (mu constant in space) as a
  first-order system for (u, p = H_u'u u + H_u'u' u'), shot over one period; lambda is an eigenvalue
  exactly where the 9 x 9 matrix of periodicity and closure is singular. Its determinant D(lambda)
  is entire, so the eigenvalues in [lower bound, -delta] are counted with multiplicity by the
  argument principle on a circle through both ends.

Eigenvalues are reported for the L2 normalisation int |w|^2 ds = 1, divided by the scale
(2 pi / L)^2 <B> (<B> the mean of B): for the homogeneous ring of one turn, lambda R^2 / B.
"""
from dataclasses import dataclass, field
from typing import Callable

import math
import numpy

from generated import numpy_kernels as kernels

from . import monodromy

RELATIVE_TARGET = 1e-10  # on the lowest eigenvalues, relative to the scale
EPS = float(numpy.finfo(float).eps)
START_MODES, MAX_MODES = 16, 256
EIGENVALUES_REPORTED = 6
RANK_TOLERANCE = 1e-9  # constraint rows: singular values below this fraction of the largest are dependent
ZERO_MODES = ("rotation about e_x", "rotation about e_y", "rotation about e_z", "spin about the tangent")


@dataclass
class ClosedRod:
    """A closed planar equilibrium: k_F(s) > 0 periodic with whole turns, tau_F = 0, F from (F2)."""
    length: float
    bending: Callable  # bending(x, order) = B^(order)(x)
    twisting: Callable
    curvature: Callable
    curvature_d1: Callable
    tension: Callable
    torsional_moment: float


@dataclass
class Sampled:
    s: numpy.ndarray
    weight: float
    density: numpy.ndarray  # (Q, 6, 6)
    frame: numpy.ndarray  # (Q, 3, 3), columns n, b, t in space
    scale: float
    force: numpy.ndarray  # (Q, 3) F in space


@dataclass
class ClosedStability:
    stable: bool  # None when undecided
    index: int
    eigenvalues: list  # lowest, normalised
    error: float  # estimate on the normalised eigenvalues (difference of the last two mode counts)
    modes: int
    zero_mode_residual: float
    scale: float
    note: str = ""
    spectra: dict = field(default_factory=dict)  # modes -> lowest normalised eigenvalues
    spectrum: list = field(default_factory=list, repr=False)  # every eigenvalue at the last mode count
    index_settled: bool = True  # False: the count moved with the last doubling of the modes (index is a lower bound)


class NotRepresentable(Exception):
    """The closed rod's numbers are beyond what float64 can decide; `fields` names the inputs ("bending",
    "twisting", "curvature", "torsional_moment") that make it so, the message says what fails."""

    def __init__(self, fields, reason):
        super().__init__(reason)
        self.fields, self.reason = tuple(fields), reason


@dataclass
class NaturalUnits:
    """The units of in_natural_units: length L / 2 pi (the radius of a one-turn ring) and stiffness <B>."""
    length: float
    stiffness: float

    def moment(self, natural):
        """A torsional moment in natural units (M3 L / (2 pi <B>)) back in the rod's own."""
        return natural * self.stiffness / self.length


def in_natural_units(rod):
    """The rod in units of length l = L / 2 pi and of stiffness <B> (x -> x / l, B, C -> B / <B>, C / <B>,
    k_F -> k_F l, F -> F l^2 / <B>, M3 -> M3 l / <B>): a change of units, under which the normalised
    eigenvalues do not move, that keeps a B or C near float64's edges (1e300, 1e-300) from overflowing
    the second variation; only the ratios (C / B, M3 l / B) stay. Returns (the rod, NaturalUnits)."""
    ell = rod.length / (2 * numpy.pi)
    with numpy.errstate(all="ignore"):
        values = numpy.asarray(rod.bending(numpy.arange(1024) * (rod.length / 1024)), dtype=float)
        top = float(numpy.max(values))
        stiffness = top * float(numpy.mean(values / top))  # the mean without overflowing its sum
    if not (numpy.isfinite(stiffness) and stiffness > 0):
        raise NotRepresentable(("bending",), f"the mean bending stiffness <B> = {stiffness:g} is not a positive float64")

    def bending(x, order=0):
        return rod.bending(ell * x) / stiffness if order == 0 else rod.bending(ell * x, 1) / stiffness * ell

    return ClosedRod(2 * numpy.pi, bending, lambda x: rod.twisting(ell * x) / stiffness,
                     lambda x: rod.curvature(ell * x) * ell, lambda x: rod.curvature_d1(ell * x) * ell * ell,
                     lambda x: rod.tension(ell * x) * ell / stiffness * ell,
                     rod.torsional_moment / stiffness * ell), NaturalUnits(ell, stiffness)


def _far_from_one(rod, points):
    """The rod's dimensionless ratios (natural units) farthest from 1, within 3 decades of the farthest: the
    fields responsible when float64 cannot decide, and a phrase giving their values. Returns (fields, phrase)."""
    with numpy.errstate(all="ignore"):
        ratios = [(("twisting", "bending"), "C / B up to", float(numpy.max(rod.twisting(points)) / numpy.min(rod.bending(points)))),
                  (("torsional_moment",), "|M3| L / (2 pi <B>) =", abs(float(rod.torsional_moment))),
                  (("curvature",), "|K| L / (2 pi) up to", float(numpy.max(numpy.abs(rod.curvature(points)))))]
    decades = [abs(math.log10(value)) if value > 0 and math.isfinite(value) else 0.0 for _, _, value in ratios]
    chosen = [r for r, d in zip(ratios, decades) if d >= max(decades) - 3 and (d > 0 or max(decades) == 0)]
    fields = tuple(dict.fromkeys(f for r in chosen for f in r[0]))
    return fields, ", ".join(f"{name} {value:.3g}" for _, name, value in chosen)


def representable(rod):
    """NotRepresentable unless the rod (in natural units) can be decided in float64: its fields and the second
    variation finite where they are sampled, and its rounding floor on the first START_MODES modes below
    some eigenvalue that could decide the verdict (the floor only grows with the modes, so otherwise no
    mode count could decide it: a stiffness ratio C / B near 1e13 or beyond)."""
    points = numpy.arange(points_for(START_MODES)) * (rod.length / points_for(START_MODES))
    with numpy.errstate(all="ignore"):
        for field, values in (("bending", rod.bending(points)), ("bending", rod.bending(points, 1)),
                              ("twisting", rod.twisting(points)), ("curvature", rod.curvature(points)),
                              ("curvature", rod.curvature_d1(points)), ("bending", rod.tension(points)),
                              ("torsional_moment", numpy.array([rod.torsional_moment]))):
            if not numpy.all(numpy.isfinite(values)):
                raise NotRepresentable((field,), f"its {field} is not finite in float64 on the ring's natural scale "
                                                 "(lengths in L / 2 pi, stiffnesses in <B>)")
        sampled = sample(rod, points_for(START_MODES))
        if not (numpy.all(numpy.isfinite(sampled.density)) and numpy.all(numpy.isfinite(sampled.force))):
            raise NotRepresentable(("twisting", "torsional_moment", "curvature"),
                                   "the second variation's entries overflow float64 (C / B, M3 L / (2 pi B) or K L / 2 pi "
                                   "beyond 1e150)")
        fields, ratios = _far_from_one(rod, points)
        units = "; are B and C in the same units?" if "twisting" in fields else ""
        try:
            values, _ = constrained_spectrum(sampled, START_MODES)
            low = lower_bound(sampled)
        except numpy.linalg.LinAlgError as failed:
            raise NotRepresentable(fields, f"{ratios}: the eigensolver fails on the second variation in float64 "
                                           f"({failed}{units})") from None
    if not numpy.all(numpy.isfinite(values)):
        raise NotRepresentable(("twisting", "torsional_moment"), "the second variation's eigenvalues are not finite in float64")
    floor = rounding_floor(values)
    if values[0] <= floor and low >= -floor:  # every eigenvalue that could decide lies within rounding of 0
        raise NotRepresentable(fields, (
            f"{ratios}: the rounding of the second variation on its first {START_MODES} Fourier modes, "
            f"2 eps |A| = {floor:.3g} times the scale (2 pi / L)^2 <B>, covers every eigenvalue that could decide "
            f"stability (the lowest lies in [{low:.3g}, {values[0]:.3g}]) and grows with the modes: float64 cannot "
            f"decide it{' (are B and C in the same units?)' if units else ''}"))


def turning_angle(curvature, length, points):
    """theta(s) = int_0^s k_F on a uniform periodic grid: mean rate times s plus the FFT antiderivative of the rest."""
    values = curvature(points)
    mean = float(numpy.mean(values))
    spectrum = numpy.fft.rfft(values - mean)
    frequencies = 2j * numpy.pi * numpy.fft.rfftfreq(points.size, d=length / points.size)
    integral = numpy.zeros_like(spectrum)
    integral[1:] = spectrum[1:] / frequencies[1:]
    periodic = numpy.fft.irfft(integral, n=points.size)
    return mean * points + periodic - periodic[0], mean


def sample(rod, points_count):
    """H, the space frame and F on a uniform grid of points_count points of [0, L)."""
    L = rod.length
    s = numpy.arange(points_count) * (L / points_count)
    B, dB, C = rod.bending(s), rod.bending(s, 1), rod.twisting(s)
    kF, dkF, M3 = rod.curvature(s), rod.curvature_d1(s), rod.torsional_moment
    zero = numpy.zeros_like(s)
    normal = kernels.force_normal(B, dB, kF, dkF)
    binormal = kernels.force_binormal(B, kF, zero, M3)
    tension = rod.tension(s)
    density = kernels.closed_density_matrix(B, C, kF, zero, normal, binormal, tension, M3)  # (Q, 6, 6)
    theta, _ = turning_angle(rod.curvature, L, s)
    t = numpy.stack([numpy.cos(theta), numpy.sin(theta), zero], axis=-1)
    n = numpy.stack([-numpy.sin(theta), numpy.cos(theta), zero], axis=-1)
    b = numpy.broadcast_to([0.0, 0.0, 1.0], t.shape)
    frame = numpy.stack([n, b, t], axis=-1)
    force = normal[:, None] * n + binormal[:, None] * b + tension[:, None] * t
    scale = (2 * numpy.pi / L) ** 2 * float(numpy.mean(B))
    return Sampled(s, L / points_count, density, frame, scale, force)


def fourier(s, length, modes):
    """L2-orthonormal complex Fourier basis exp(2 pi i j s / L) / sqrt(L), j = -modes..modes: (Q, 2 modes + 1).
    On the uniform grid s_k = k L / Q the phases are the Q-th roots of unity at (j k mod Q): a table, not Q (2m+1) exp."""
    j = numpy.arange(-modes, modes + 1)
    q = s.size
    if numpy.array_equal(s, numpy.arange(q) * (length / q)):
        roots = numpy.exp(2j * numpy.pi * numpy.arange(q) / q) / numpy.sqrt(length)
        return roots[numpy.outer(numpy.arange(q), j) % q]
    return numpy.exp(2j * numpy.pi * numpy.outer(s, j) / length) / numpy.sqrt(length)


def stiffness_matrix(sampled, modes):
    """int z^* H z ds on the modes of (u1, u2, u3): Hermitian (3m, 3m), from the FFT of each entry of H.

    Entry (a, b) of block (i, j) is c_ij(a - b) conj(D_i(a)) D_j(b), c_ij the trapezoid Fourier
    coefficient of H_ij and D = 1 on u, 2 pi i a / L on u' (exact for the modes when Q > 4 modes).
    Block (i, j) sums its four (u or u', u or u') parts in the order of the 36 entries, each gathered from a
    contiguous row of coefficients.
    """
    q = sampled.s.size
    length = q * sampled.weight
    j = numpy.arange(-modes, modes + 1)
    m = j.size
    coefficients = numpy.fft.fft(sampled.density, axis=0) / q  # (Q, 6, 6): c(k) at index k mod Q
    rows = numpy.ascontiguousarray(coefficients.transpose(1, 2, 0))  # (6, 6, Q)
    difference = (j[:, None] - j[None, :]) % q
    rate = 2j * numpy.pi * j / length
    left, right = numpy.conj(rate)[:, None], rate[None, :]
    matrix = numpy.empty((3 * m, 3 * m), dtype=complex)
    for a in range(3):
        for b in range(3):
            block = rows[a, b][difference] + rows[a, b + 3][difference] * right
            block += rows[a + 3, b][difference] * left
            block += rows[a + 3, b + 3][difference] * left * right
            matrix[a * m:(a + 1) * m, b * m:(b + 1) * m] = block
    return (matrix + matrix.conj().T) / 2


def closure_rows(sampled, basis):
    """int u x t ds = int (u2 n - u1 b) ds in space: three rows on the basis."""
    m = basis.shape[1]
    rows = numpy.zeros((3, 3 * m), dtype=complex)
    n, b = sampled.frame[:, :, 0], sampled.frame[:, :, 1]
    rows[:, m:2 * m] = sampled.weight * n.T @ basis
    rows[:, 0:m] = -sampled.weight * b.T @ basis
    return rows


def zero_mode_fields(sampled):
    """u of the rigid rotations about e_x, e_y, e_z (E^T e_j) and of the spin (0, 0, 1): (4, Q, 3)."""
    rigid = [sampled.frame[:, j, :] for j in range(3)]  # row j of E: the Frenet components of e_j
    spin = numpy.zeros_like(rigid[0])
    spin[:, 2] = 1.0
    return numpy.stack(rigid + [spin])


def zero_mode_rows(sampled, basis):
    """int z0 . u ds (z0 real): L2-orthogonality to each zero mode."""
    fields = zero_mode_fields(sampled)
    return numpy.stack([numpy.concatenate([sampled.weight * basis.T @ f[:, c] for c in range(3)]) for f in fields])


def _real_columns(matrix):
    """X U: each component's modes exp(+-i a s) recombined into sqrt(2) cos, sqrt(2) sin (U unitary)."""
    shaped = matrix.reshape(matrix.shape[:-1] + (3, -1))
    modes = shaped.shape[-1] // 2
    plus, minus = shaped[..., modes + 1:], shaped[..., modes - 1::-1]
    real = numpy.concatenate([shaped[..., modes:modes + 1], (plus + minus) / numpy.sqrt(2),
                              (plus - minus) * (-1j / numpy.sqrt(2))], axis=-1)
    return real.reshape(matrix.shape)


def real_form(matrix, rows):
    """U^H A U and rows U: the same form on the real cos / sin basis (real up to rounding)."""
    right = _real_columns(matrix)
    both = _real_columns(right.conj().T).conj().T
    rows = _real_columns(rows).real.copy() if rows.shape[0] else numpy.zeros(rows.shape)
    return ((both + both.T) / 2).real.copy(), rows


def _null_space(rows):
    _, singular, vt = numpy.linalg.svd(rows)
    rank = int(numpy.sum(singular > RANK_TOLERANCE * singular[0]))
    return vt[rank:].conj().T, rank


def real_forms(sampled, modes):
    """The second variation and the 3 closure then 4 zero-mode rows, on the real Fourier modes."""
    basis = fourier(sampled.s, sampled.s.size * sampled.weight, modes)
    return real_form(stiffness_matrix(sampled, modes), numpy.vstack([closure_rows(sampled, basis), zero_mode_rows(sampled, basis)]))


def admissible_form(sampled, modes, remove_zero_modes=True, closure=True, forms=None):
    """(the second variation on the admissible space, its orthonormal basis on the real Fourier modes);
    `forms` is real_forms(sampled, modes) when already computed."""
    matrix, rows = forms if forms is not None else real_forms(sampled, modes)
    rows = rows[(0 if closure else 3):(7 if remove_zero_modes else 3)]
    if not rows.shape[0]:
        return matrix, numpy.eye(matrix.shape[0])
    null, _ = _null_space(rows)
    return null.T @ matrix @ null, null


def constrained_spectrum(sampled, modes, remove_zero_modes=True, closure=True, forms=None):
    """Eigenvalues (ascending, normalised) of the second variation on the admissible Fourier space, and its matrix."""
    matrix, _ = admissible_form(sampled, modes, remove_zero_modes, closure, forms)
    return numpy.linalg.eigvalsh(matrix) / sampled.scale, matrix


def eigenvalue_curves(pencil, moments, count=EIGENVALUES_REPORTED):
    """The lowest normalised eigenvalues at each M3 of `moments`: (len(moments), count).

    H is affine in M3 and the admissible space does not depend on it, so the reduced matrix is
    A(0) + M3 (A(1) - A(0)); `pencil` is the one critical_torsional_moment kept."""
    a0, slope = pencil["a0"], pencil["slope"]
    return numpy.array([numpy.linalg.eigvalsh(a0 + m * slope)[:count] for m in moments]) / pencil["scale"]


def periodic_antiderivative(values, length):
    """int_0^s of samples on a uniform periodic grid (axis 0), by FFT: exact for the trigonometric interpolant
    of a field of mean zero (the mean, which the closure makes 0 up to truncation, is dropped)."""
    spectrum = numpy.fft.rfft(values, axis=0)
    frequencies = 2j * numpy.pi * numpy.fft.rfftfreq(values.shape[0], d=length / values.shape[0])
    spectrum[0] = 0
    spectrum[1:] /= frequencies[1:].reshape((-1,) + (1,) * (values.ndim - 1))
    integral = numpy.fft.irfft(spectrum, n=values.shape[0], axis=0)
    return integral - integral[0]


def lowest_mode(rod, modes):
    """The lowest eigenvector drawn in space: (s, the ring's points, the displacement of each point), (Q,) and (Q, 3).

    The rotation w = u1 n + u2 b + u3 t moves the centerline by dx' = w x t = u2 n - u1 b; the
    displacement is scaled so that its largest component is +1 (which fixes its sign)."""
    sampled = sample(rod, points_for(modes))
    matrix, null = admissible_form(sampled, modes)
    _, vectors = numpy.linalg.eigh(matrix)
    coefficients = null @ vectors[:, 0]
    length = sampled.s.size * sampled.weight
    real_basis = _real_columns(numpy.tile(fourier(sampled.s, length, modes), 3))[:, :2 * modes + 1].real
    u = real_basis @ coefficients.reshape(3, -1).T  # (Q, 3): u1, u2, u3
    n, b, t = (sampled.frame[:, :, j] for j in range(3))
    displacement = periodic_antiderivative(u[:, 1:2] * n - u[:, 0:1] * b, length)
    displacement -= displacement.mean(axis=0)
    largest = numpy.unravel_index(numpy.argmax(numpy.abs(displacement)), displacement.shape)
    displacement /= displacement[largest]
    points = periodic_antiderivative(t - t.mean(axis=0), length)
    return sampled.s, points - points.mean(axis=0), displacement


def zero_mode_residual(sampled, modes, forms=None):
    """Largest |P A P z0| / (|A| |P z0|) of the four zero modes, P the projection on the closed perturbations:
    0 for true zero modes. |A| is the largest diagonal entry of A (the order of its largest eigenvalue)."""
    matrix, rows = forms if forms is not None else real_forms(sampled, modes)
    _, _, closure = numpy.linalg.svd(rows[:3], full_matrices=False)  # orthonormal rows spanning the closure rows
    project = lambda v: v - closure.T @ (closure @ v)
    size = float(numpy.max(numpy.abs(numpy.diag(matrix))))
    worst = 0.0
    for row in rows[3:]:
        mode = project(row)  # the mode's coordinates on the real basis, within the closed perturbations
        worst = max(worst, float(numpy.linalg.norm(project(matrix @ mode)) / (size * numpy.linalg.norm(mode))))
    return worst


def points_for(modes):
    return max(256, 8 * (2 * modes + 1))


def rounding_floor(values):
    """2 eps |A|_2 on the normalised eigenvalues (|A|_2 the largest |eigenvalue|): what rounding moves them
    by, to first order, twice: once the eigensolver (LAPACK's own error bound, eps |A|_2) and once the
    rounding of A's entries as they are formed (Weyl). One alone was exceeded, by 15 %, by a mode at its
    threshold (M3 = sqrt(8) on one BLAS thread). A stiff C / B makes it large; it grows like modes^2."""
    return float(2 * numpy.finfo(float).eps * numpy.max(numpy.abs(values)))


def spectral(rod, target=RELATIVE_TARGET, start=START_MODES, limit=MAX_MODES):
    """Modes doubled until the lowest eigenvalues move by at most target (relative to the scale), or
    until rounding (rounding_floor) would stop the next doubling from getting closer."""
    spectra, modes, previous = {}, start, None
    while True:
        sampled = sample(rod, points_for(modes))
        forms = real_forms(sampled, modes)
        values, _ = constrained_spectrum(sampled, modes, forms=forms)
        if not numpy.all(numpy.isfinite(values)):
            raise NotRepresentable(("twisting", "torsional_moment"), f"the second variation's eigenvalues on {modes} "
                                                                     "Fourier modes are not finite in float64")
        spectra[modes] = values[:EIGENVALUES_REPORTED]
        floor = rounding_floor(values)
        wanted = target * max(1.0, abs(values[0]))
        if previous is not None:
            change = float(numpy.max(numpy.abs(values[:EIGENVALUES_REPORTED] - previous[:EIGENVALUES_REPORTED])))
            error = max(change, floor)
            settled = int(numpy.sum(values < -error)) == int(numpy.sum(previous < -error))  # the index, not only the lowest
            if error <= wanted and settled or 2 * modes > limit or 4 * floor > wanted:
                break
        previous, modes = values, 2 * modes
    residual = zero_mode_residual(sampled, modes, forms)
    lowest = values[:EIGENVALUES_REPORTED]
    index = int(numpy.sum(values < -error))
    half = index if previous is None else int(numpy.sum(previous < -error))
    # an eigenvalue within its error of 0 leaves the verdict open only when none is clearly negative:
    # one below -error already makes the rod unstable (its count, the index, is then a lower bound)
    undecided = index == 0 and bool(numpy.any(numpy.abs(values) <= error))
    near_zero = int(numpy.sum(numpy.abs(values) <= error))
    note = ""
    if error > wanted and floor >= change:
        note = (f"the rounding floor eps |A| = {floor:.3g} of the second variation on {modes} modes (its largest eigenvalue "
                f"is {floor / numpy.finfo(float).eps:.3g} times the scale: a stiff C / B?) is above the relative target {target:g}")
    elif error > wanted:
        note = f"the lowest eigenvalues moved by {error:.3g} from {modes // 2} to {modes} modes (limit {limit})"
    if index and near_zero:
        nearest = float(values[numpy.argmin(numpy.abs(values))])
        # no upper bound: eigenvalues near 0 may sit at every Fourier mode, kept or not (a soft twist C / B << 1)
        note = (note + "; " if note else "") + (f"unstable: {index} eigenvalues below -{error:.3g}; {near_zero} more within "
                                                f"the error of 0 on the {modes} modes kept (e.g. {nearest:.3g}: a mode at its "
                                                f"threshold?): their sign is undecided, so the index is at least {index} and "
                                                "no upper bound is known (modes not kept may hold more)")
    if index != half:  # Ritz values bound the true eigenvalues from above: their count below 0 bounds the index from below
        note = (note + "; " if note else "") + (f"the index is not settled on the modes kept: {index} eigenvalues below "
                                                f"-{error:.3g} on {modes} modes, {half} on {modes // 2}; the rod is unstable "
                                                f"and its index is at least {index}")
    if undecided:
        nearest = float(values[numpy.argmin(numpy.abs(values))])
        note = (note + "; " if note else "") + (f"the eigenvalue {nearest:.3g} lies within its error estimate {error:.3g} "
                                                f"of 0 (a threshold to this accuracy): stability undecided")
    return ClosedStability(None if undecided else index == 0, index, [float(v) for v in lowest], error, modes,
                           residual, sampled.scale, note, {k: [float(x) for x in v] for k, v in spectra.items()},
                           [float(v) for v in values], index == half and not (index and near_zero))


def pencil_ends(sampled0, sampled1, modes):
    """The reduced second variation at two M3 on one admissible basis: the constraint rows depend on the frame
    alone (not on M3), so the null space is found once, as constrained_spectrum would find it for each."""
    matrix0, rows = real_forms(sampled0, modes)
    matrix1, _ = real_form(stiffness_matrix(sampled1, modes), numpy.zeros((0, rows.shape[1])))
    null, _ = _null_space(rows)
    return null.T @ matrix0 @ null, null.T @ matrix1 @ null


def critical_torsional_moment(rod_at, bound, modes=START_MODES, pencil=None, unit=1.0):
    """Smallest M3 in (0, bound] where the ring loses stability: H is affine in M3, so the reduced matrix
    is A0 + M3 A1 and the answer is the smallest positive root of the pencil (None if above bound).

    rod_at(M3) -> ClosedRod; `unit` a natural size of M3 (<B> K), where the slope is sampled so that it
    is not lost to the rounding of A0. Modes are doubled until the root moves by at most RELATIVE_TARGET.
    The error adds rounding: 8 eps (|v|^T |A0| |v| + M3 |v|^T |A1| |v|) / |v^T A1 v| at the root's null vector v
    (first order, entrywise).
    A dict `pencil` receives the last A0, A1 (as slope), the scale and the modes (for eigenvalue_curves).
    Already unstable (or neutral) at M3 = 0: (0, 0, modes): no threshold to lose."""
    previous = None
    while True:
        sampled0, sampled1 = sample(rod_at(0.0), points_for(modes)), sample(rod_at(unit), points_for(modes))
        a0, a_unit = pencil_ends(sampled0, sampled1, modes)
        slope = (a_unit - a0) / unit
        if pencil is not None:
            pencil.update(a0=a0, slope=slope, scale=sampled0.scale, modes=modes)
        spectrum0 = numpy.linalg.eigvalsh(a0)
        lowest = spectrum0[0]
        if lowest <= EPS * float(numpy.max(numpy.abs(spectrum0))):  # |A0|_2 of the symmetric A0
            return 0.0, 0.0, modes  # unstable (or neutral) already without torsion
        factor = numpy.linalg.cholesky(a0)
        inverse = numpy.linalg.inv(factor)
        generalised, vectors = numpy.linalg.eigh(inverse @ slope @ inverse.T)
        negative = [i for i, mu in enumerate(generalised) if mu < 0]
        value = -1 / generalised[negative[0]] if negative else numpy.inf  # eigh is ascending: the most negative mu
        if previous is not None and (abs(value - previous) <= RELATIVE_TARGET * abs(value) or 2 * modes > MAX_MODES
                                     or (numpy.isinf(value) and numpy.isinf(previous))):
            error = 0.0
            if numpy.isfinite(value):
                null = inverse.T @ vectors[:, negative[0]]
                null /= numpy.linalg.norm(null)
                size = numpy.abs(null)  # entrywise rounding of A0 and A1 seen by the null vector (not |A|_2: modes^2 looser)
                rounding = 8 * EPS * (size @ numpy.abs(a0) @ size + value * (size @ numpy.abs(slope) @ size)) / abs(null @ slope @ null)
                error = abs(value - previous) + rounding
            return (None if value > bound else float(value)), float(error), modes
        previous, modes = value, 2 * modes


# ---- the second method: monodromy of the constrained Jacobi equations ----

ROTATE = numpy.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # u -> u x t on (n, b, t)
CONTOUR_START = 128
STEP_NORM = 0.05  # h ||A|| at most this on the shooting mesh that locates eigenvalues
COUNT_STEP_NORM = 0.2  # and on the one that counts them (the phase of D needs far less)
COUNT_WORK = 1 << 22  # budget of the monodromy count: RK4 steps times contour points (about 10 s)


class CountBudget(Exception):
    """The monodromy count would need more than COUNT_WORK steps times points."""


def count_budget_message(steps, points):
    """Why the count stops: `points` contour points (those evaluated and the batch it was about to evaluate),
    each shot with `steps` RK4 steps, exceed COUNT_WORK."""
    shown = lambda n: f"{n}" if n < 10 ** 12 else f"{float(n):.3g}"  # a step count can have hundreds of digits
    return (f"the monodromy count needs {shown(steps)} RK4 steps on each of at least {points} contour points, "
            f"{shown(steps * points)} steps x points, over its budget of {COUNT_WORK}")


def jacobi_system(sampled):
    """The lambda-free part of X' = (A0 - lambda E) X, X = (u, p, c, mu), at the sample points: (Q, 12, 12).

    u' = P^-1 (p - Q u), p' = (R - lambda) u + Q^T u' - t x mu, c' = E (u x t), mu' = 0; with the
    scalings p -> p l / <B>, c -> c / l, mu -> mu l^2 / <B> (l = L / 2 pi) every block is of order one.
    """
    h = sampled.density
    r, q, p = h[:, :3, :3], h[:, 3:, :3], h[:, 3:, 3:]
    pinv = numpy.linalg.inv(p)
    system = numpy.zeros((h.shape[0], 12, 12))
    system[:, 0:3, 0:3] = -pinv @ q
    system[:, 0:3, 3:6] = pinv
    system[:, 3:6, 0:3] = r - numpy.swapaxes(q, 1, 2) @ pinv @ q
    system[:, 3:6, 3:6] = numpy.swapaxes(q, 1, 2) @ pinv
    system[:, 3:6, 9:12] = ROTATE.T @ numpy.swapaxes(sampled.frame, 1, 2)  # t x mu = -(mu x t)
    system[:, 6:9, 0:3] = sampled.frame @ ROTATE
    length = sampled.s.size * sampled.weight
    ell, b = length / (2 * numpy.pi), sampled.scale * (length / (2 * numpy.pi)) ** 2
    scales = numpy.array([1.0] * 3 + [ell / b] * 3 + [1 / ell] * 3 + [ell ** 2 / b] * 3)
    return system * scales[None, :, None] / scales[None, None, :], ell / b  # lambda enters the scaled p' as lambda l / <B>


def lower_bound(sampled):
    """min over s of the least eigenvalue of R - Q^T P^-1 Q: no eigenvalue lies below it (normalised)."""
    h = sampled.density
    r, q, p = h[:, :3, :3], h[:, 3:, :3], h[:, 3:, 3:]
    schur = r - numpy.swapaxes(q, 1, 2) @ numpy.linalg.solve(p, q)
    return float(numpy.min(numpy.linalg.eigvalsh((schur + numpy.swapaxes(schur, 1, 2)) / 2))) / sampled.scale


UNIFORM = 64 * EPS  # H and k_F equal to this, relative, at every sample: a ring (monodromy.ring_monodromy)


def uniform_ring(rod, sampled):
    """True where H and k_F are the same at every sample (to rounding): the Jacobi system is equivariant."""
    density, curvature = sampled.density, rod.curvature(sampled.s)
    with numpy.errstate(all="ignore"):
        return bool(numpy.max(numpy.abs(density - density[:1])) <= UNIFORM * numpy.max(numpy.abs(density))
                    and numpy.max(numpy.abs(curvature - curvature[0])) <= UNIFORM * abs(curvature[0]))


@dataclass
class Shooting:
    """The Jacobi system sampled for `steps` RK4 steps (2 steps + 1 points, s = L being s = 0), reused by
    every contour batch of one count."""
    steps: int
    system: numpy.ndarray
    lam_scale: float  # a normalised eigenvalue times this is lambda in the scaled system
    ring: bool
    turn: numpy.ndarray  # the frame's rotation over one step (used on a ring)


def shooting_system(rod, steps, sampled=None):
    """Shooting for `steps` steps; `sampled` is sample(rod, 2 steps) when already computed."""
    sampled = sampled if sampled is not None and sampled.s.size == 2 * steps else sample(rod, 2 * steps)
    system, factor = jacobi_system(sampled)
    system = numpy.concatenate([system, system[:1]])  # s = L is s = 0 (the Frenet frame closes)
    return Shooting(steps, system, sampled.scale * factor, uniform_ring(rod, sampled), sampled.frame[2] @ sampled.frame[0].T)


def shooting_matrix(rod, eigenvalues, steps, prepared=None):
    """The 9 x 9 periodicity-and-closure matrix at each normalised eigenvalue candidate (complex array), by RK4
    (monodromy: all candidates and steps as stacked products; a ring by powering its one step);
    `prepared` is shooting_system(rod, steps) when already sampled."""
    shooting = prepared if prepared is not None and prepared.steps == steps else shooting_system(rod, steps)
    lam = numpy.asarray(eigenvalues, dtype=complex).ravel() * shooting.lam_scale
    h = rod.length / steps
    if shooting.ring:
        total = monodromy.ring_monodromy(shooting.system, lam, h, shooting.turn)
    else:
        total = monodromy.monodromy(shooting.system, lam, h)
    matrix = total.copy()  # rows u, p, c; columns u, p, mu at s = 0
    matrix[:, range(6), range(6)] -= 1.0
    return matrix


def shooting_steps(rod, lowest, norm=STEP_NORM, sampled=None):
    """RK4 steps with h ||A|| at most `norm` (||A|| the largest 2-norm on 512 samples; on a ring, whose samples
    are one matrix turned, that of the first); `sampled` is sample(rod, 512) when already computed."""
    sampled = sampled if sampled is not None else sample(rod, 512)
    system, factor = jacobi_system(sampled)
    if uniform_ring(rod, sampled):
        system = system[:1]
    with numpy.errstate(all="ignore"):
        size = float(numpy.max(numpy.linalg.norm(system, 2, axis=(1, 2)))) + abs(lowest) * sampled.scale * factor
        steps = rod.length * size / norm
    if not numpy.isfinite(steps):
        raise CountBudget(f"the Jacobi system's norm is {size:g} in float64: no step count can shoot it")
    return max(256, int(numpy.ceil(steps)))


COUNT_RESOLUTION = 1e-6  # the count's contour crosses the real axis no closer to 0 than this (normalised)
PHASE_STEP = numpy.pi / 4  # the contour is refined until no step of the phase of D exceeds this


def contour_gap(eigenvalues, resolution=COUNT_RESOLUTION):
    """Where the count's contour crosses the real axis near 0: -gap, with gap >= resolution and no
    (approximate) eigenvalue within gap / 2 of -gap, so that the phase of D is smooth there."""
    gap, values = resolution, numpy.asarray(eigenvalues, dtype=float)
    while values.size and numpy.min(numpy.abs(values + gap)) < gap / 2:
        gap *= 2
    return gap


def count_below(rod, gap=COUNT_RESOLUTION, steps=None):
    """Eigenvalues (normalised, with multiplicity) in [lower bound, -gap], by the argument principle.

    D(lambda) vanishes to order 4 at lambda = 0 (the zero modes), so D / lambda^4 is entire and its
    phase is smooth near 0; its winding along a circle through the lower bound and -gap counts the
    rest. The contour is bisected where a step of the phase exceeds pi / 4 (near the real axis an
    eigenvalue close to -gap needs short steps there, not everywhere), then once more everywhere to
    confirm the count. Returns (count, lower bound, distance of the winding from a whole number,
    contour points).
    """
    sampled = sample(rod, 512)
    low = lower_bound(sampled) * 1.05 - gap
    if not numpy.isfinite(low):
        raise CountBudget(f"the monodromy count's lower bound on the eigenvalues is {low:g} in float64 (a C / B near 0?)")
    if low >= -gap:
        return 0, low, 0.0, 0
    steps = steps or shooting_steps(rod, low, COUNT_STEP_NORM, sampled)
    prepared = {}
    centre, radius = (low - gap) / 2, (-gap - low) / 2
    evaluated = {"points": 0}

    def values_at(angles):
        evaluated["points"] += angles.size
        if steps * evaluated["points"] > COUNT_WORK:  # a soft C or a large M3 makes the Jacobi system stiff
            raise CountBudget(count_budget_message(steps, evaluated["points"]))
        circle = centre + radius * numpy.exp(1j * angles)
        with numpy.errstate(all="ignore"):
            if not prepared:
                prepared["shooting"] = shooting_system(rod, steps, sampled)
            determinants = (numpy.linalg.det(shooting_matrix(rod, circle, steps, prepared["shooting"]))
                            / circle ** len(ZERO_MODES))
        if not numpy.all(numpy.isfinite(determinants)) or not numpy.all(determinants != 0):
            raise CountBudget(f"the monodromy determinant D(lambda) / lambda^4 is not a finite nonzero float64 on the "
                              f"count's contour (radius {radius:.3g}): its phase cannot be followed")
        return determinants

    def refined(angles, values, everywhere):
        increments = numpy.abs(numpy.angle(values[1:] / values[:-1]))
        split = numpy.ones(increments.size, bool) if everywhere else increments > PHASE_STEP
        middles = (angles[:-1] + angles[1:])[split] / 2
        merged = numpy.concatenate([angles, middles])
        order = numpy.argsort(merged, kind="stable")
        return merged[order], numpy.concatenate([values, values_at(middles)])[order]

    angles = 2 * numpy.pi * numpy.arange(CONTOUR_START + 1) / CONTOUR_START
    values = values_at(angles[:-1])
    values = numpy.append(values, values[0])  # the circle closes
    confirmed = None
    while True:
        increments = numpy.angle(values[1:] / values[:-1])
        turns = float(numpy.sum(increments)) / (2 * numpy.pi)
        if numpy.max(numpy.abs(increments)) > PHASE_STEP:
            angles, values = refined(angles, values, everywhere=False)
            continue
        if confirmed is not None and round(confirmed) == round(turns):
            break
        confirmed = turns
        angles, values = refined(angles, values, everywhere=True)
    return int(round(turns)), low, abs(turns - round(turns)), angles.size - 1


def smallest_singular(rod, eigenvalue, steps):
    """sigma_min / sigma_max of the shooting matrix at a real normalised eigenvalue: 0 exactly at eigenvalues."""
    singular = numpy.linalg.svd(shooting_matrix(rod, numpy.array([eigenvalue]), steps)[0], compute_uv=False)
    return float(singular[-1] / singular[0])
