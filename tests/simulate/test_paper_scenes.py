"""The shipped scenes against the paper and against independent integrations."""
import math

import mpmath
import numpy
import pytest

from rods.cli import main
from simulate.solvers import magnus
from simulate.families import fields
from simulate.run import run
from simulate.scene.schema import load
from tests.simulate.scenes import SHIPPED, variant


def _summary(tmp_path, name, changes=None):
    scene = load(variant(tmp_path, name, name, changes) if changes else SHIPPED / f"{name}.toml")
    status, summary = run(scene, tmp_path / "out")
    return status, summary


# The paper chose k_F(0) so that the three helices share the axis angle. For Fig. 2c its rounded
# k_F(0) = 0.22 gives beta = 0.22 B(0) / M3 = 4.80009, so the angles agree to about 2e-5 only.
@pytest.mark.parametrize("name, radius, agreement", [("fig2a", 4.0, 1e-12), ("fig2b", 4.0, 1e-12), ("fig2c", 4.36, 3e-5)])
def test_initial_radius_lancret_ratio_and_axis_angle_match_the_paper(tmp_path, name, radius, agreement):
    status, summary = _summary(tmp_path, name, {("output", "want"): ["curvature"]})
    assert status == 0
    assert abs(summary["initial_radius"] - radius) < 0.01  # the paper quotes x(0) ~ 4 and ~ 4.36
    assert summary["constants"]["lancret_ratio"] == pytest.approx(4.8, rel=agreement)
    assert summary["axis_angle"] == pytest.approx(math.atan(4.8), rel=agreement)


@pytest.mark.parametrize("name", ["fig2a", "fig2b", "fig2c"])
def test_the_generalized_helix_is_force_free_to_rounding(tmp_path, name):
    _, summary = _summary(tmp_path, name, {("output", "want"): ["force", "residual"]})
    assert summary["force_max"] < 1e-15 and summary["residual_max"] < 1e-15


def _frenet_serret_reference(scene, length, digits=30):
    """x(length) from mpmath's Taylor integrator of (sf1)-(sf3) and x' = t, at `digits` digits."""
    with mpmath.workdps(digits):
        M3 = mpmath.mpf(scene.torsional_moment)
        bending = lambda x: scene.bending.high_precision(x)
        ratio = mpmath.mpf(scene.settings["initial_curvature"]) * bending(0) / M3  # beta from k_F(0), (lan2)
        def rhs(x, y):
            t, n, b = y[0:3], y[3:6], y[6:9]
            k, tau = ratio * M3 / bending(x), M3 / bending(x)
            return [k * n[i] for i in range(3)] + [-k * t[i] + tau * b[i] for i in range(3)] + [-tau * n[i] for i in range(3)] + list(t)
        a = mpmath.atan(ratio)
        kF0 = ratio * M3 / bending(0)
        x0 = kF0 * bending(0) ** 2 / (M3**2 + kF0**2 * bending(0) ** 2)
        start = [0, mpmath.sin(a), mpmath.cos(a), -1, 0, 0, 0, -mpmath.cos(a), mpmath.sin(a), x0, 0, 0]
        solution = mpmath.odefun(rhs, 0, start)
        return numpy.array([float(v) for v in solution(mpmath.mpf(length))[9:]])


@pytest.mark.parametrize("name", ["fig2b", "fig2c"])
def test_centerline_agrees_with_a_30_digit_frenet_serret_integration(tmp_path, name):
    length = 12.0
    scene = load(variant(tmp_path, name, name, {("rod", "length"): length, ("output", "want"): ["centerline"],
                                               ("output", "samples"): 2}))
    status, summary = run(scene, tmp_path / "out")
    ours = numpy.loadtxt(tmp_path / "out" / name / "centerline.csv", delimiter=",", skiprows=1)[-1, 1:]
    reference = _frenet_serret_reference(scene, length)
    assert status == 0 and numpy.max(numpy.abs(ours - reference)) < scene.tolerance


def test_magnus_integrator_keeps_the_frame_orthonormal_and_matches_the_spectral_centerline(tmp_path):
    scene = load(SHIPPED / "fig2c.toml")
    family = fields(scene)
    frame0 = numpy.column_stack([[0, math.sin(family.axis_angle), math.cos(family.axis_angle)], [-1, 0, 0],
                                 [0, -math.cos(family.axis_angle), math.sin(family.axis_angle)]])
    path = magnus.integrate(family.curvature, family.torsion, scene.length, 4000, frame0, [family.initial_radius, 0, 0])
    frames, positions = path.frames, path.positions
    drift = max(numpy.max(numpy.abs(Q.T @ Q - numpy.eye(3))) for Q in frames)
    assert drift < 1e-12 and path.orthonormality < 1e-12 and frames.shape == (4001, 3, 3)
    run(scene, tmp_path / "out")
    spectral = numpy.loadtxt(tmp_path / "out" / "fig2c" / "centerline.csv", delimiter=",", skiprows=1)[-1, 1:]
    assert numpy.max(numpy.abs(positions[-1] - spectral)) < 1e-8


def test_circular_helix_on_a_varying_rod_is_not_an_equilibrium(tmp_path):
    status, summary = _summary(tmp_path, "circular_helix_counterexample", {("solution", "expect"): None})
    assert status == 2 and summary["verdict"] == "not-an-equilibrium"
    assert summary["equilibrium_residual_max"] == pytest.approx(2 * 0.24 * 0.05 * 0.007, rel=1e-12)
    assert not (tmp_path / "out" / "circular_helix_counterexample" / "centerline.csv").exists()


def test_the_shipped_counterexample_expects_its_verdict(tmp_path):
    status, summary = _summary(tmp_path, "circular_helix_counterexample")
    assert status == 0 and summary["expected"] == "not-an-equilibrium"


def test_circular_helix_on_a_homogeneous_rod_is_an_equilibrium(tmp_path):
    status, summary = _summary(tmp_path, "circular_helix_counterexample",
                               {("rod", "bending"): "1", ("solution", "expect"): None})
    assert status == 0 and summary["verdict"] == "equilibrium" and "centerline" in summary["computed"]


def test_the_dna_ring_closes(tmp_path):
    _, summary = _summary(tmp_path, "dna_ring")
    assert summary["total_turning"] == pytest.approx(2 * math.pi, abs=1e-10)
    assert summary["closure_gap"] < 1e-9


def test_spectral_and_closed_form_centerlines_agree(tmp_path):
    # B linear has a closed form; the same profile written as a non-polynomial forces the spectral route.
    _, closed = _summary(tmp_path, "fig2b", {("output", "want"): ["centerline"]})
    closed_points = numpy.loadtxt(tmp_path / "out" / "fig2b" / "centerline.csv", delimiter=",", skiprows=1)
    scene = load(variant(tmp_path, "fig2b", "fig2b_spectral", {("rod", "bending"): "1 + 0.007*s + 0*exp(s/1000)",
                                                                ("output", "want"): ["centerline"]}))
    status, spectral = run(scene, tmp_path / "out")
    assert "closed form" in closed["computed"]["centerline"]["method"]
    spectral_points = numpy.loadtxt(tmp_path / "out" / "fig2b_spectral" / "centerline.csv", delimiter=",", skiprows=1)
    assert numpy.max(numpy.abs(spectral_points - closed_points)) < 1e-10


def test_straight_rod_twist_follows_the_twisting_stiffness(tmp_path):
    _, summary = _summary(tmp_path, "straight_twisted")
    table = numpy.loadtxt(tmp_path / "out" / "straight_twisted" / "twist-density.csv", delimiter=",", skiprows=1)
    s, k3 = table[:, 0], table[:, 1]
    assert k3.max() == pytest.approx(0.2 / 0.4, rel=1e-9) and s[k3.argmax()] == pytest.approx(10.0)


def test_an_unreachable_tolerance_is_reported_and_fails_under_strict(tmp_path):
    path = variant(tmp_path, "fig2c", "too_strict", {("rod", "length"): 20, ("output", "tolerance"): 1e-18,
                                                     ("output", "want"): ["centerline"]})
    status, summary = run(load(path), tmp_path / "out")
    assert status == 0 and summary["warnings"] and "tolerance 1e-18 not met" in summary["warnings"][0]
    assert main(["scene", str(path), "--strict", "--out", str(tmp_path / "cli")]) == 1


def test_the_material_frame_of_a_twisted_helix_turns_at_the_twist_density(tmp_path):
    """d1' . d2 = k3 = M3 / C (from d_i' = k x d_i), by central differences of the written directors."""
    status, summary = run(load(SHIPPED / "twisted_helix.toml"), tmp_path)
    assert status == 0
    frame = numpy.loadtxt(tmp_path / "twisted_helix" / "material-frame.csv", delimiter=",", skiprows=1)
    twist = numpy.loadtxt(tmp_path / "twisted_helix" / "twist-density.csv", delimiter=",", skiprows=1)
    s, d1, d2 = frame[:, 0], frame[:, 1:4], frame[:, 4:7]
    h = s[1] - s[0]
    turning = numpy.einsum("ij,ij->i", (d1[2:] - d1[:-2]) / (2 * h), d2[1:-1])
    k3 = 0.05 / (1 + 0.2 * numpy.cos(0.05 * s[1:-1]))
    assert numpy.allclose(twist[1:-1, 1], k3, rtol=1e-14)
    assert numpy.max(numpy.abs(turning - k3)) < 1e-5  # central differences, h = 0.01
    torsion = 0.05 / (1 + 0.1 * numpy.sin(0.04 * s[1:-1] + 2))
    assert numpy.max(numpy.abs(twist[1:-1, 2] - (k3 - torsion))) < 1e-14
