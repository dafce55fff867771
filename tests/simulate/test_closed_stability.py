"""The closed-rod stability solver (simulate/solvers/closed_stability.py) against Michell, the mode
matrices, a discretised closed rod and its own second method."""
import dataclasses
import math
import re

import numpy
import pytest

from generated import numpy_kernels as kernels
from simulate.solvers import closed_stability as closed
from tests.simulate.closed_discrete_rod import closed_ring_spectrum


def ring(moment, curvature=0.5, a0=0.0, b0=0.0, c0=None, twisting=lambda x: 1.3 + 0 * x):
    """The (ring) family: B = a0 cos Ks + b0 sin Ks + c0 / K^2, f3 from (f3per), one turn."""
    c0 = curvature ** 2 if c0 is None else c0
    stiffness = (kernels.ring_stiffness, kernels.ring_stiffness_d1, kernels.ring_stiffness_d2)

    def bending(x, order=0):
        return stiffness[0](x, curvature, a0, b0, c0) if order == 0 else stiffness[order](x, curvature, a0, b0)

    return closed.ClosedRod(2 * math.pi / curvature, bending, twisting, lambda x: numpy.full_like(x, curvature),
                            lambda x: 0 * x, lambda x: kernels.ring_tension(x, curvature, a0, b0), moment)


def planar(depth, twisting=1.5, length=50.0):
    """A closed planar k_F = c / B rod with three equal soft spots (dna_ring's profile), c = 2 pi / int 1/B."""
    third, width = length / 3, 1.2
    spots = lambda x: sum(numpy.exp(-(((x - 8 - j * third + length / 2) % length - length / 2) / width) ** 2) for j in range(3))
    spot_rate = lambda x: sum(-2 * (((x - 8 - j * third + length / 2) % length - length / 2) / width ** 2)
                              * numpy.exp(-(((x - 8 - j * third + length / 2) % length - length / 2) / width) ** 2) for j in range(3))
    bending = lambda x, order=0: 1 - depth * spots(x) if order == 0 else -depth * spot_rate(x)
    grid = numpy.arange(4096) * (length / 4096)
    constant = 2 * math.pi / (numpy.mean(1 / bending(grid)) * length)
    return closed.ClosedRod(length, bending, lambda x: numpy.full_like(x, twisting),
                            lambda x: kernels.planar_curvature(bending(x), constant),
                            lambda x: kernels.planar_curvature_d1(bending(x), bending(x, 1), constant), lambda x: 0 * x, 0.0)


@pytest.mark.parametrize("twisting", [0.2, 1.0, 1.3, 7.0])
@pytest.mark.parametrize("curvature, c0", [(0.5, 0.25), (2.0, 12.0)])
def test_michell_sqrt_3_to_1e_10_whatever_c(twisting, curvature, c0):
    bending = c0 / curvature ** 2
    value, error, _ = closed.critical_torsional_moment(
        lambda m: ring(m, curvature, c0=c0, twisting=lambda x: twisting + 0 * x), bound=100 * bending * curvature)
    assert abs(value / (bending * curvature) - math.sqrt(3)) <= 1e-10
    assert error <= 1e-10 * value


def test_ring_eigenvalues_are_the_mode_matrices_eigenvalues():
    """Homogeneous ring: the spectrum (zero modes removed) is that of H_k for k >= 2 (twice each) and
    of the constrained modes k = 0, 1 (from the density kernel, assembled here independently)."""
    moment, radius = 0.5, 2.0
    found = closed.spectral(ring(moment))
    h = numpy.asarray(kernels.closed_density_matrix(1.0, 1.3, 1 / radius, 0.0, 0.0, moment / radius, 0.0, moment))
    expected = []
    for k in range(2, 6):
        lift = numpy.vstack([numpy.eye(3), 1j * k / radius * numpy.eye(3)])
        expected += 2 * list(numpy.linalg.eigvalsh(lift.conj().T @ h @ lift) * radius ** 2)
    lowest = sorted(expected)[:2]
    assert numpy.allclose(found.eigenvalues[:2], lowest, rtol=0, atol=1e-10)
    assert found.stable is True and found.index == 0


def test_the_index_counts_unstable_modes_with_multiplicity():
    """Past sqrt(k^2 - 1) mode k is unstable, twice (cos and sin): index 2, 4, 6 at M3 R / B = 2, 3, 4."""
    for ratio, index in ((1.5, 0), (2.0, 2), (3.0, 4), (4.0, 6)):
        found = closed.spectral(ring(ratio * 0.5))
        assert found.index == index and found.stable is (index == 0)


def test_the_zero_modes_are_there_and_are_removed():
    """Without the zero-mode rows exactly four eigenvalues are 0 (three rigid rotations, the spin)."""
    for rod, modes in ((ring(0.5), 16), (ring(0.4, a0=0.05, b0=0.03), 32), (planar(0.5), 96)):
        sampled = closed.sample(rod, closed.points_for(modes))
        values, _ = closed.constrained_spectrum(sampled, modes, remove_zero_modes=False)
        near = numpy.sort(numpy.abs(values))
        assert near[3] <= 1e-9 and near[4] >= 1e-3
        assert closed.zero_mode_residual(sampled, modes) <= 1e-8  # the truncation of E(s)^T Omega
        removed, _ = closed.constrained_spectrum(sampled, modes)
        assert removed.size == values.size - 4 and numpy.min(numpy.abs(removed)) >= 1e-3


def test_the_closure_constraint_matters():
    """The stable ring is unstable among perturbations that do not keep it closed (the k = 0, 1 modes)."""
    sampled = closed.sample(ring(0.5), closed.points_for(16))
    free, _ = closed.constrained_spectrum(sampled, 16, remove_zero_modes=False, closure=False)
    assert numpy.sum(free < -1e-3) == 2
    assert closed.spectral(ring(0.5)).index == 0


def test_spectral_convergence_on_an_inhomogeneous_ring_and_a_soft_spotted_rod():
    """The lowest eigenvalue's change per doubling of the modes falls faster and faster (spectral, not algebraic)."""
    soft_twist = lambda x: 1 / (0.8 + 0.6 * numpy.cos(0.5 * x))  # every Fourier mode present
    for rod, sizes in ((ring(0.7, a0=0.08, b0=0.05, twisting=soft_twist), (2, 4, 8, 16, 32)), (planar(0.5), (8, 16, 32, 64, 128))):
        values = [closed.constrained_spectrum(closed.sample(rod, closed.points_for(m)), m)[0][0] for m in sizes]
        changes = numpy.abs(numpy.diff(values))
        assert changes[-1] <= 1e-6 * max(1.0, abs(values[-1]))
        above = changes[changes > 1e-12 * max(1.0, abs(values[-1]))]  # above the rounding floor
        ratios = above[:-1] / above[1:]
        assert ratios.size >= 1 and numpy.all(numpy.diff(ratios) > 0) and ratios[-1] > 100


def test_the_monodromy_count_agrees_with_the_spectral_index():
    """Argument principle on D(lambda) / lambda^4 against the Rayleigh-Ritz index, homogeneous and not."""
    cases = [ring(0.5), ring(1.25), ring(1.25, a0=0.04, b0=0.02, twisting=lambda x: 1.3 + 0.3 * numpy.cos(0.5 * x)),
             ring(1.6, a0=0.04, twisting=lambda x: 0.8 + 0 * x)]
    for rod in cases:
        found = closed.spectral(rod)
        count, low, distance, _ = closed.count_below(rod)
        assert count == found.index and distance <= 1e-3
        assert low <= found.eigenvalues[0]


def test_the_monodromy_matrix_is_singular_exactly_at_the_spectral_eigenvalues():
    rod = ring(1.25, a0=0.04, b0=0.02, twisting=lambda x: 1.3 + 0.3 * numpy.cos(0.5 * x))
    found = closed.spectral(rod)
    steps = closed.shooting_steps(rod, max(abs(v) for v in found.eigenvalues[:3]))
    for value in found.eigenvalues[:3]:
        at = closed.smallest_singular(rod, value, steps)
        beside = closed.smallest_singular(rod, value + 1e-3 * max(1.0, abs(value)), steps)
        assert at <= 1e-3 * beside  # sigma_min is linear in the distance: the two methods agree to 1e-6 relative


def test_a_discretised_closed_ring_converges_to_the_same_spectrum():
    """N frames on the N-gon, constrained Hessian with the fitted multiplier: error falls like 1/N^2."""
    for ratio in (1.0, 2.5):
        continuum = closed.spectral(ring(ratio * 0.5)).eigenvalues
        errors = []
        for N in (32, 64, 128):
            discrete, force, residual = closed_ring_spectrum(N, 2.0, 1.0, 1.3, ratio * 0.5)
            assert residual <= 1e-8  # the N-gon is a discrete equilibrium with this F
            axial = ratio * 0.5 / 2.0  # F = M3 / R along the axis, to the polygon's O(1/N^2)
            assert numpy.allclose(force[:2], 0, atol=1e-10) and abs(force[2] - axial) <= 3 / N ** 2 * axial
            assert numpy.sum(discrete < 0) == closed.spectral(ring(ratio * 0.5)).index
            errors.append(abs(discrete[0] - continuum[0]))
        assert errors[2] < errors[1] / 3 < errors[0] / 9


def test_a_discretised_closed_ring_loses_stability_near_sqrt_3():
    """The discrete threshold (secant on the lowest eigenvalue) tends to sqrt(3) like 1/N^2."""
    errors = []
    for N in (32, 64):
        lo, hi = 1.6, 1.9
        f = lambda r: closed_ring_spectrum(N, 2.0, 1.0, 0.7, r * 0.5)[0][0]
        flo, fhi = f(lo), f(hi)
        for _ in range(6):
            mid = hi - fhi * (hi - lo) / (fhi - flo)
            lo, flo, hi, fhi = hi, fhi, mid, f(mid)
        errors.append(abs(hi - math.sqrt(3)))
    assert errors[1] < errors[0] / 3 and errors[1] < 2e-3


def test_an_unsettled_index_states_no_upper_bound_below_the_true_index():
    """Michell's ring at M3 R / B = 400 has index 798 (modes k = 2..400 twice: M3 R / B > sqrt(k^2 - 1)); on
    64 modes the count is not settled. The note said "the index 76 may be up to 298": any upper bound it
    states must be one, and the lower bound it states must be one too."""
    found = closed.spectral(ring(400.0, curvature=1.0, c0=1.0, twisting=lambda x: 1.4 + 0 * x), limit=64)
    true_index = 2 * sum(1 for k in range(2, 1000) if 400.0 > math.sqrt(k * k - 1))
    assert true_index == 798 and not found.index_settled and found.stable is False
    assert 0 < found.index <= true_index
    assert all(int(bound) >= true_index for bound in re.findall(r"may be up to (\d+)", found.note)), found.note
    assert f"at least {found.index}" in found.note


@pytest.mark.parametrize("factor", [1e300, 1e-300])
def test_natural_units_keep_a_ring_near_float64s_edges_decidable(factor):
    """B, C and M3 all times 1e300 (or 1e-300) leave C / B and M3 R / B alone: the same verdict and Michell's
    threshold scaled, where the second variation used to overflow (or underflow) float64."""
    rod = ring(1.5 * factor, curvature=1.0, c0=factor, twisting=lambda x: 1.4 * factor + 0 * x)
    natural, units = closed.in_natural_units(rod)
    closed.representable(natural)
    found = closed.spectral(natural)
    plain = closed.spectral(ring(1.5, curvature=1.0, c0=1.0, twisting=lambda x: 1.4 + 0 * x))
    assert found.stable is True and found.index == 0
    assert numpy.allclose(found.eigenvalues, plain.eigenvalues, rtol=0, atol=1e-9)
    critical, error, _ = closed.critical_torsional_moment(lambda m: dataclasses.replace(natural, torsional_moment=m),
                                                          bound=100.0, unit=1.0)
    assert abs(units.moment(critical) / factor - math.sqrt(3)) <= 1e-10 and error <= 1e-10 * critical


@pytest.mark.parametrize("twisting, named", [(4.2e29, ("twisting", "bending")), (1.4e300, ("twisting", "bending"))])
def test_a_stiffness_ratio_beyond_float64_is_not_representable(twisting, named):
    """C / B = 4.2e29 (SI B against C in kT nm) or 1.4e300: rounding covers every eigenvalue that could decide."""
    natural, _ = closed.in_natural_units(ring(0.0, curvature=1.0, c0=1.0, twisting=lambda x: twisting + 0 * x))
    with pytest.raises(closed.NotRepresentable) as refused:
        closed.representable(natural)
    assert refused.value.fields == named and f"C / B up to {twisting:.3g}" in refused.value.reason


def _rk4_loop(rod, eigenvalues, steps):
    """The shooting matrix by the plain loop over RK4 steps on the 12-dimensional state (the reference)."""
    sampled = closed.sample(rod, 2 * steps)
    system, factor = closed.jacobi_system(sampled)
    system = numpy.concatenate([system, system[:1]])
    lam = numpy.asarray(eigenvalues, dtype=complex) * sampled.scale * factor
    h = rod.length / steps
    state = numpy.zeros((lam.size, 12, 9), dtype=complex)
    state[:, list(range(6)) + [9, 10, 11], range(9)] = 1.0

    def rate(index, x):
        y = system[index] @ x
        y[:, 3:6] -= lam[:, None, None] * x[:, 0:3]
        return y

    for step in range(steps):
        k1 = rate(2 * step, state)
        k2 = rate(2 * step + 1, state + h / 2 * k1)
        k3 = rate(2 * step + 1, state + h / 2 * k2)
        k4 = rate(2 * step + 2, state + h * k3)
        state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    matrix = state[:, :9, :].copy()
    matrix[:, range(6), range(6)] -= 1.0
    return matrix


@pytest.mark.parametrize("rod, uniform", [(ring(1.25), True), (ring(1.25, a0=0.04, b0=0.02), False), (planar(0.5), False)])
def test_the_batched_shooting_is_the_rk4_loop_to_rounding(rod, uniform):
    """Stacked step polynomials and the pairwise product (and a ring's powered step) against the loop over steps."""
    steps = 96
    assert closed.uniform_ring(rod, closed.sample(rod, 2 * steps)) is uniform
    circle = -0.4 + 0.9 * numpy.exp(1j * numpy.linspace(0.0, 2 * math.pi, 7))
    expected, found = _rk4_loop(rod, circle, steps), closed.shooting_matrix(rod, circle, steps)
    assert numpy.max(numpy.abs(found - expected)) <= 1e-12 * numpy.max(numpy.abs(expected))
    determinants = numpy.linalg.det(expected)
    assert numpy.max(numpy.abs(numpy.linalg.det(found) - determinants) / numpy.abs(determinants)) <= 1e-10
