"""An independent second variation of a closed rod: N frames on a regular N-gon, the Hessian of the
discrete Lagrangian sum (1/2h) theta^T K theta - F . sum h t_k (theta the rotation vector of
R_k^T R_(k+1)), perturbations exp(psi_k) R_k turning each frame in space.

The twist per segment is M3 h / C; the closing pair compares R_(N-1) with R_0 turned by the total
twist about its tangent, so a twist that is not a whole number of turns is allowed (the frames are
periodic, the twist is carried by the closing pair). F, the multiplier of closure, is solved from the
first-order conditions by least squares and its residual returned. Pair Hessians by central differences.
"""
import numpy

from tests.simulate.discrete_rod import hat, pair_energy, rotation


def about_z(angle):
    c, s = numpy.cos(angle), numpy.sin(angle)
    return numpy.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def ring_frames(N, radius, twist_total):
    """Frenet frames (n, b, t) of the regular N-gon's edges turned by k twist_total / N about t."""
    angles = 2 * numpy.pi * (numpy.arange(N) + 0.5) / N
    frames = []
    for k, a in enumerate(angles):
        t = numpy.array([numpy.cos(a + numpy.pi / 2), numpy.sin(a + numpy.pi / 2), 0.0])
        b = numpy.array([0.0, 0.0, 1.0])
        n = numpy.cross(b, t)
        frames.append(numpy.column_stack([n, b, t]) @ about_z(k * twist_total / N))
    return numpy.array(frames), 2 * radius * numpy.sin(numpy.pi / N)


def _pairs(frames, twist_total):
    right = numpy.concatenate([frames[1:], frames[:1] @ about_z(twist_total)[None]])
    return frames, right


def local_derivatives(frames, twist_total, h, stiffness, delta=1e-4):
    """Gradient (N, 6) and Hessian (N, 6, 6) of each pair energy in (psi_left, psi_right)."""
    left, right = _pairs(frames, twist_total)
    N = len(frames)

    def energy(d):
        return pair_energy(rotation(numpy.broadcast_to(d[:3], (N, 3))) @ left,
                           rotation(numpy.broadcast_to(d[3:], (N, 3))) @ right, h, stiffness)

    unit = numpy.eye(6) * delta
    gradient = numpy.stack([(energy(unit[i]) - energy(-unit[i])) / (2 * delta) for i in range(6)], -1)
    hessian = numpy.zeros((N, 6, 6))
    for i in range(6):
        for j in range(i, 6):
            total = sum(sign * energy(si * unit[i] + sj * unit[j])
                        for si, sj, sign in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)))
            hessian[:, i, j] = hessian[:, j, i] = total / (4 * delta ** 2)
    return gradient, hessian


def assemble(frames, local):
    N = len(frames)
    size = 3 * N
    full = numpy.zeros((size, size) if local.ndim == 3 else size)
    for p in range(N):
        blocks = (p, (p + 1) % N)
        for a in range(2):
            ia = slice(3 * blocks[a], 3 * blocks[a] + 3)
            if local.ndim == 2:
                full[ia] += local[p, 3 * a:3 * a + 3]
                continue
            for b in range(2):
                ib = slice(3 * blocks[b], 3 * blocks[b] + 3)
                full[ia, ib] += local[p, 3 * a:3 * a + 3, 3 * b:3 * b + 3]
    return full


def closed_ring_spectrum(N, radius, bending, twisting, moment):
    """Normalised eigenvalues (ascending; Hessian / (h (2 pi / L)^2 B)) of the constrained discrete Hessian,
    zero modes removed, and the relative residual of the first-order conditions with the fitted F."""
    twist_total = moment * 2 * numpy.pi * radius / twisting
    frames, h = ring_frames(N, radius, twist_total)
    stiffness = numpy.array([bending, bending, twisting])
    gradient, hessian = local_derivatives(frames, twist_total, h, stiffness)
    g = assemble(frames, gradient)
    tangents = frames[:, :, 2]
    # first order: g_k - h t_k x F = 0  ->  g_k = -h hat(F) t_k = h hat(t_k) F
    design = numpy.vstack([h * hat(t) for t in tangents])
    force, *_ = numpy.linalg.lstsq(design, g, rcond=None)
    residual = float(numpy.linalg.norm(g - design @ force) / numpy.linalg.norm(numpy.concatenate([g, design @ force, [1e-300]])))
    total = assemble(frames, hessian)
    for k, t in enumerate(tangents):  # -h F . (psi x (psi x t)) / 2: Hessian -h (F t^T + t F^T - 2 (F . t) I) / 2
        block = -h / 2 * (numpy.outer(force, t) + numpy.outer(t, force) - 2 * (force @ t) * numpy.eye(3))
        total[3 * k:3 * k + 3, 3 * k:3 * k + 3] += block
    total = (total + total.T) / 2
    rows = [numpy.concatenate([h * hat(t)[j] for t in tangents]) for j in range(3)]  # sum psi_k x t_k = 0
    rows += [numpy.tile(numpy.eye(3)[j], N) for j in range(3)]  # rigid rotations
    rows += [numpy.concatenate(list(tangents))]  # spin
    _, singular, vt = numpy.linalg.svd(numpy.array(rows))
    null = vt[int(numpy.sum(singular > 1e-9 * singular[0])):].T
    scale = h * (1 / radius) ** 2 * bending
    return numpy.linalg.eigvalsh(null.T @ total @ null) / scale, force, residual
