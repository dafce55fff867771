"""The closed rod's density matrix against the Lagrangian W(k) - F . d3 evaluated directly, written here.

At a point the Frenet frame turns with omega = k_F b + tau_F t, the directors are it turned by xi
about t with xi' = M3 / C - tau_F, and the frame is perturbed by exp(eps [E u]x) with u = u0 + u1 s
on (n, b, t). The strains are read off D^T D' (D' by mpmath.diff at 30 digits) and the second
eps-derivative of the Lagrangian density at eps = 0 must be z^T H z with z = (u0, u1).
"""
import random

import mpmath
import numpy
import pytest

from generated import mpmath_kernels, numpy_kernels


def _hat(v):
    return mpmath.matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _about_t(angle):
    return mpmath.matrix([[mpmath.cos(angle), -mpmath.sin(angle), 0], [mpmath.sin(angle), mpmath.cos(angle), 0], [0, 0, 1]])


def lagrangian_second_derivative(bending, twisting, curvature, torsion, force, moment, u0, u1, xi0):
    omega = _hat([0, curvature, torsion])
    frenet = lambda s: mpmath.expm(omega * s)
    directors = lambda s: frenet(s) * _about_t(xi0 + (moment / twisting - torsion) * s)

    def perturbed(eps, s):
        u = [u0[i] + u1[i] * s for i in range(3)]
        w = frenet(s) * mpmath.matrix(u)
        return mpmath.expm(_hat(w) * eps) * directors(s)

    def density(eps):
        frame = perturbed(eps, 0)
        rate = mpmath.matrix(3, 3)
        for i in range(3):
            for j in range(3):
                rate[i, j] = mpmath.diff(lambda s: perturbed(eps, s)[i, j], 0)
        twist = frame.T * rate
        k = [twist[2, 1], twist[0, 2], twist[1, 0]]
        energy = (bending * (k[0] ** 2 + k[1] ** 2) + twisting * k[2] ** 2) / 2
        space_force = mpmath.matrix(force)  # the Frenet frame is the space frame at s = 0
        return energy - sum(space_force[i] * frame[i, 2] for i in range(3))

    return mpmath.diff(density, 0, 2)


@pytest.mark.parametrize("seed", range(4))
def test_the_density_matrix_is_the_second_variation_of_the_lagrangian(seed):
    rng = random.Random(seed)
    bending, twisting = rng.uniform(0.5, 2), rng.uniform(0.5, 2)
    curvature, torsion, moment = rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)
    force = [rng.uniform(-1, 1) for _ in range(3)]
    u0, u1 = [rng.uniform(-1, 1) for _ in range(3)], [rng.uniform(-1, 1) for _ in range(3)]
    with mpmath.workdps(30):
        direct = lagrangian_second_derivative(bending, twisting, curvature, torsion, force, moment, u0, u1, rng.uniform(0, 6))
        matrix = mpmath_kernels.closed_density_matrix(bending, twisting, curvature, torsion, *force, moment)
        z = mpmath.matrix(u0 + u1)
        form = (z.T * mpmath.matrix(matrix) * z)[0]
        assert abs(form - direct) < mpmath.mpf(10) ** -15 * (1 + abs(direct))  # the nested mpmath.diff limits it
    numeric = numpy.asarray(numpy_kernels.closed_density_matrix(bending, twisting, curvature, torsion, *force, moment))
    z = numpy.array(u0 + u1)
    assert abs(z @ numeric @ z - float(direct)) < 1e-12 * (1 + abs(float(direct)))


def test_the_mode_threshold_is_where_the_ring_mode_matrix_is_singular():
    """H_k built from the density matrix at k_F = 1/R, F = (0, M3 / R, 0): singular at M3 R / B = sqrt(k^2 - 1)."""
    radius, bending = 2.0, 1.5
    for twisting in (0.4, 1.0, 3.0):
        for k in (2, 3, 4):
            moment = numpy_kernels.ring_mode_threshold(k) * bending / radius
            h = numpy.asarray(numpy_kernels.closed_density_matrix(bending, twisting, 1 / radius, 0.0, 0.0, moment / radius,
                                                                  0.0, moment))
            lift = numpy.vstack([numpy.eye(3), 1j * k / radius * numpy.eye(3)])
            mode = lift.conj().T @ h @ lift
            eigenvalues = numpy.linalg.eigvalsh(mode)
            assert abs(eigenvalues[0]) < 1e-12 * abs(eigenvalues).max()
            assert eigenvalues[1] > 0
