"""The Jacobi matrices against a finite-difference linearisation of the nonlinear statics, written here.

The statics: directors R (columns d_i), k_i = M . d_i / (B, B, C), R' = R [k]x, x' = d3, F' = 0,
M' = F x d3. A perturbation Y = (w, delta x, delta F, delta M) is taken in director components of
the space vectors; each column of A is the eps-derivative (central differences) of the perturbed
right-hand side, moved back to director components. In the Frenet frame (xi = 0 at the point)
the frame turns slower than the directors by xi' = M3 / C - tau_F about t.
"""
import random
import sys

import numpy
import pytest

from generated import mpmath_kernels, numpy_kernels

EPSILON = 1e-6


def _hat(v):
    return numpy.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _rotation(v):
    angle = numpy.linalg.norm(v)
    if angle == 0:
        return numpy.eye(3)
    k = _hat(v / angle)
    return numpy.eye(3) + numpy.sin(angle) * k + (1 - numpy.cos(angle)) * k @ k


def _rates(directors, force, moment, bending, twisting):
    """(k in space, x', F', M') of the nonlinear statics."""
    strains = directors.T @ moment / numpy.array([bending, bending, twisting])
    tangent = directors[:, 2]
    return directors @ strains, tangent, numpy.zeros(3), numpy.cross(force, tangent)


def director_matrix(bending, twisting, twist, force):
    """A in the director basis at a point where the directors are the space axes."""
    moment = numpy.array([bending * twist[0], bending * twist[1], twisting * twist[2]])
    columns = []
    for j in range(12):
        y = numpy.zeros(12)
        y[j] = 1.0
        w, r, f, m = y[:3], y[3:6], y[6:9], y[9:]
        plus, minus = [_rates(_rotation(e * w), force + e * f, moment + e * m, bending, twisting)
                       for e in (EPSILON, -EPSILON)]
        k_rate, x_rate, f_rate, m_rate = [(p - q) / (2 * EPSILON) for p, q in zip(plus, minus)]
        w_rate = k_rate - numpy.cross(w, twist)  # delta k = W' + W x k
        body = [w_rate, x_rate, f_rate, m_rate]
        current = [w, r, f, m]
        columns.append(numpy.concatenate([b - numpy.cross(twist, c) for b, c in zip(body, current)]))
    return numpy.array(columns).T


def frenet_matrix(bending, twisting, curvature, torsion, moment3, normal, binormal, tension):
    twist = numpy.array([0.0, curvature, moment3 / twisting])
    matrix = director_matrix(bending, twisting, twist, numpy.array([normal, binormal, tension]))
    turning = (moment3 / twisting - torsion) * numpy.array([[0, -1, 0], [1, 0, 0], [0, 0, 0]])
    return matrix + numpy.kron(numpy.eye(4), turning)


def _draw(rng):
    return dict(bending=rng.uniform(0.3, 3), twisting=rng.uniform(0.3, 3), curvature=rng.uniform(0.05, 2),
                torsion=rng.uniform(-2, 2), torsional_moment=rng.uniform(-1, 1), force_normal=rng.uniform(-1, 1),
                force_binormal=rng.uniform(-1, 1), tension=rng.uniform(-1, 1))


def _oracle(v):
    return frenet_matrix(v["bending"], v["twisting"], v["curvature"], v["torsion"], v["torsional_moment"],
                         v["force_normal"], v["force_binormal"], v["tension"])


@pytest.mark.parametrize("seed", range(10))
def test_the_jacobi_matrix_is_the_linearised_statics(seed):
    values = _draw(random.Random(seed))
    kernel = numpy_kernels.jacobi_matrix(**{a: values[a] for a in numpy_kernels.ARGUMENTS["jacobi_matrix"]})
    assert numpy.max(numpy.abs(kernel - _oracle(values))) < 1e-8


@pytest.mark.parametrize("seed", range(5))
def test_the_straight_matrix_is_the_linearised_statics_without_the_axial_pair(seed):
    values = {**_draw(random.Random(seed)), "curvature": 0.0}
    kept = [i for i in range(12) if i not in (5, 8)]
    oracle = _oracle(values)
    assert numpy.all(oracle[[5, 8], :] == 0) or numpy.max(numpy.abs(oracle[[5, 8], :])) < 1e-9
    assert numpy.max(numpy.abs(numpy.delete(oracle[:, [5, 8]], [5, 8], axis=0))) < 1e-9  # they feed nothing
    arguments = numpy_kernels.ARGUMENTS["jacobi_matrix_straight"]
    kernel = numpy_kernels.jacobi_matrix_straight(**{a: values[a] for a in arguments})
    assert numpy.max(numpy.abs(kernel - oracle[numpy.ix_(kept, kept)])) < 1e-8


def test_the_mpmath_matrix_equals_the_numpy_matrix():
    values = _draw(random.Random(99))
    arguments = numpy_kernels.ARGUMENTS["jacobi_matrix"]
    high = mpmath_kernels.jacobi_matrix(**{a: values[a] for a in arguments})
    low = numpy_kernels.jacobi_matrix(**{a: values[a] for a in arguments})
    assert numpy.max(numpy.abs(numpy.array(high.tolist(), dtype=float) - low)) < 1e-15


def test_a_wrong_sign_in_the_statics_is_seen(monkeypatch):
    """The oracle is sharp: F x d3 replaced by d3 x F in the moment balance moves A."""
    values = _draw(random.Random(5))
    right = _oracle(values)
    original = _rates
    flipped = lambda R, f, m, b, c: (lambda k, x, df, dm: (k, x, df, -dm))(*original(R, f, m, b, c))
    monkeypatch.setattr(sys.modules[__name__], "_rates", flipped)
    assert numpy.max(numpy.abs(_oracle(values) - right)) > 1e-3
