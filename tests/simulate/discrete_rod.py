"""An independent second variation: the energy of a discretised clamped rod and its Hessian.

N segments with frames R_k at s_k = (k + 1/2) L / N, clamps at s = 0 and L (not varied), the bending
and twisting energy of each pair of neighbouring frames sum (1/2l) theta^T K theta with theta the
rotation vector of R_l^T R_r and l their distance; perturbations turn each frame by exp(psi_k),
subject to the clamped end position (sum psi_k x t_k = 0). The Hessian is taken by central
differences of the pair energies. Used on equilibria with F = 0 (no constraint-curvature term).
"""
import numpy


def hat(v):
    out = numpy.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    return out - numpy.swapaxes(out, -1, -2)

def rotation(v):
    angle = numpy.linalg.norm(v, axis=-1)[..., None, None]
    safe = numpy.where(angle > 0, angle, 1.0)
    k = hat(v) / safe
    return numpy.eye(3) + numpy.sin(angle) * k + (1 - numpy.cos(angle)) * k @ k

def log_vector(R):
    cosine = numpy.clip((numpy.trace(R, axis1=-2, axis2=-1) - 1) / 2, -1, 1)
    angle = numpy.arccos(cosine)
    skew = numpy.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    factor = numpy.where(angle > 1e-8, angle / (2 * numpy.sin(numpy.where(angle > 1e-8, angle, 1.0))), 0.5 + angle**2 / 12)
    return factor[..., None] * skew

def pair_energy(left, right, length, stiffness):
    theta = log_vector(numpy.swapaxes(left, -1, -2) @ right)
    return 0.5 / length * numpy.sum(stiffness * theta**2, axis=-1)

def lowest(L, N, strain, stiffness, delta=1e-4):
    """Lowest eigenvalue of the projected Hessian on the rod exp(s [strain]) of length L."""
    h = L / N
    centres = (numpy.arange(N) + 0.5) * h
    frames = rotation(centres[:, None] * strain)
    ends = rotation(numpy.array([[0.0, 0, 0], L * strain]))
    # chain: clamp, R_0..R_{N-1}, clamp; lengths h/2, h, ..., h, h/2
    chain = numpy.concatenate([ends[:1], frames, ends[1:]])
    lengths = numpy.full(N + 1, h); lengths[0] = lengths[-1] = h / 2
    n = 3 * N
    H = numpy.zeros((n, n))
    # local hessian of each pair in (psi_left, psi_right), 6 variables; the clamps are not varied
    local = numpy.zeros((N + 1, 6, 6))
    def energy(dl, dr):
        return pair_energy(rotation(dl) @ chain[:-1], rotation(dr) @ chain[1:], lengths, stiffness)
    unit = numpy.eye(6) * delta
    for i in range(6):
        for j in range(i, 6):
            total = 0
            for si, sj, sign in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)):
                d = si * unit[i] + sj * unit[j]
                total = total + sign * energy(numpy.broadcast_to(d[:3], (N + 1, 3)), numpy.broadcast_to(d[3:], (N + 1, 3)))
            local[:, i, j] = local[:, j, i] = total / (4 * delta**2)
    for p in range(N + 1):  # pair p joins chain p (segment p-1) and chain p+1 (segment p)
        for a, seg_a in ((0, p - 1), (1, p)):
            for b, seg_b in ((0, p - 1), (1, p)):
                if 0 <= seg_a < N and 0 <= seg_b < N:
                    H[3*seg_a:3*seg_a+3, 3*seg_b:3*seg_b+3] += local[p, 3*a:3*a+3, 3*b:3*b+3]
    tangents = frames[:, :, 2]
    constraint = numpy.concatenate([-hat(t) for t in tangents], axis=1)  # d x_end = h sum psi_k x t_k
    _, _, vt = numpy.linalg.svd(constraint)
    Z = vt[3:].T
    return numpy.linalg.eigvalsh(Z.T @ H @ Z)[0]

def critical(N, strain, stiffness, low, high):
    """The length at which the lowest eigenvalue changes sign, by the Illinois variant of regula falsi."""
    f_low, f_high = lowest(low, N, strain, stiffness), lowest(high, N, strain, stiffness)
    if not f_low > 0 > f_high:
        raise ValueError(f"no sign change of the lowest eigenvalue on [{low}, {high}]: {f_low}, {f_high}")
    side = 0
    for _ in range(60):
        point = (low * f_high - high * f_low) / (f_high - f_low)
        value = lowest(point, N, strain, stiffness)
        if value > 0:
            low, f_low = point, value
            if side == 1:
                f_high /= 2
            side = 1
        else:
            high, f_high = point, value
            if side == -1:
                f_low /= 2
            side = -1
        if high - low < 1e-10 * point:
            break
    return point

