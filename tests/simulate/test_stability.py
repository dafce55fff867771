"""The clamped conjugate-point test: Greenhill, the matrix exponential, a discretised Hessian, the scenes."""
import json
from pathlib import Path

import mpmath
import numpy
import pytest

import rods
from generated import mpmath_kernels, numpy_kernels
from simulate.solvers import stability
from simulate.compute import validate
from simulate.scene.errors import SceneError

from . import discrete_rod

SCENES = Path(__file__).resolve().parents[2] / "scenes"
GREENHILL = 8.98681891581813  # twice the first positive root of tan x = x
GREENHILL_SCENE = (SCENES / "greenhill.toml").read_text()


def _greenhill(length, bending, twisting, moment):
    text = (GREENHILL_SCENE.replace("length = 12", f"length = {length!r}").replace('bending = "1"', f'bending = "{bending!r}"')
            .replace('twisting = "0.7"', f'twisting = "{twisting!r}"').replace("torsional_moment = 1.0", f"torsional_moment = {moment!r}"))
    return rods.loads(text, "greenhill")


@pytest.mark.parametrize("bending, twisting, moment", [(1.0, 0.7, 1.0), (2.5, 0.1, 0.3), (0.4, 9.0, -2.0), (1.0, 1.0, 1.0)])
def test_greenhill_clamped_value_for_any_twisting_stiffness(bending, twisting, moment):
    exact = GREENHILL * bending / abs(moment)
    summary = rods.compute(_greenhill(1.5 * exact, bending, twisting, moment), want=["stability"]).summary
    error = abs(summary["critical_length"] - exact)
    assert error <= 1e-10 * exact
    assert error <= summary["critical_length_error"] <= 1e-10 * exact
    assert summary["clamped_stable"] is False


def test_greenhill_is_a_double_root_that_the_measure_only_touches():
    """The straight rod is symmetric about its axis: the determinant touches zero without changing sign."""
    scene = _greenhill(12.0, 1.0, 0.7, 1.0)
    found = stability.critical_length(stability.jacobi_matrix(scene, validate(scene)[1]),
                                      12.0, whole_rod=True)
    assert found.conjugate_points == [pytest.approx(GREENHILL, rel=1e-12)]
    before = found.measure[(found.nodes > 1.0) & (found.nodes < GREENHILL - 0.1)]
    after = found.measure[found.nodes > GREENHILL + 0.1]
    assert numpy.all(before > 0) and numpy.all(after > 0)  # no sign change, and not singular at every s
    assert numpy.min(numpy.abs(found.measure[numpy.abs(found.nodes - GREENHILL) < 0.2])) < 0.05


def test_a_rod_shorter_than_its_critical_length_is_clamped_stable():
    summary = rods.compute(_greenhill(0.9 * GREENHILL, 1.0, 0.7, 1.0), want=["stability"]).summary
    assert summary["critical_length"] is None and summary["clamped_stable"] is True


def _helix_matrix(twisting, curvature=0.24, moment=0.05):
    """The homogeneous free-standing helix (B = 1, tau_F = M3, F = 0): A is constant in the Frenet frame."""
    return lambda points: numpy.broadcast_to(numpy_kernels.jacobi_matrix(1.0, twisting, curvature, moment, 0.0, 0.0, 0.0, moment),
                                             (numpy.size(points), 12, 12)).copy()


def _exponential_roots(twisting, guesses, curvature="0.24", moment="0.05"):
    """Roots of det of the kinematic block of expm(A s) applied to the clamped start, at 30 digits."""
    with mpmath.workdps(30):
        matrix = mpmath_kernels.jacobi_matrix(1, mpmath.mpf(twisting), mpmath.mpf(curvature), mpmath.mpf(moment), 0, 0, 0,
                                              mpmath.mpf(moment))
        determinant = lambda s: mpmath.det(mpmath.expm(matrix * s)[0:6, 6:12])
        return [float(mpmath.findroot(determinant, mpmath.mpf(g))) for g in guesses]


@pytest.mark.parametrize("twisting", ["1", "1.7"])
def test_conjugate_points_agree_with_the_matrix_exponential(twisting):
    found = stability.critical_length(_helix_matrix(float(twisting)), 60.0, whole_rod=True)
    assert len(found.conjugate_points) >= 2
    exact = _exponential_roots(twisting, found.conjugate_points[:2])
    for computed, reference in zip(found.conjugate_points, exact):
        assert abs(computed - reference) <= 1e-10 * reference
    assert abs(found.critical_length - exact[0]) <= found.error <= 1e-10 * exact[0]


def test_a_discretised_hessian_changes_sign_at_the_critical_length_at_second_order():
    """B = C = 1 helix: k = (0, k_F, tau_F) in the director frame, F = 0, so the energy Hessian alone decides."""
    computed = stability.critical_length(_helix_matrix(1.0), 40.0).critical_length
    strain, stiffness = numpy.array([0.0, 0.24, 0.05]), numpy.ones(3)
    lengths = [discrete_rod.critical(n, strain, stiffness, 0.9 * computed, 1.1 * computed) for n in (40, 80, 160)]
    order = numpy.log2((lengths[0] - lengths[1]) / (lengths[1] - lengths[2]))
    assert 1.8 < order < 2.2, (lengths, order)
    extrapolated = lengths[2] + (lengths[2] - lengths[1]) / (2 ** order - 1)
    assert abs(extrapolated - computed) <= 1e-5 * computed, (extrapolated, computed)
    below, above = (discrete_rod.lowest(f * lengths[2], 160, strain, stiffness) for f in (0.99, 1.01))
    assert below > 0 > above


@pytest.mark.parametrize("path", sorted(SCENES.glob("*.toml")), ids=lambda p: p.stem)
def test_every_shipped_open_scene_reports_its_critical_length(path):
    scene = rods.load(path)
    if scene.twisting is None:
        with pytest.raises(SceneError, match="twisting.*stability needs C"):
            rods.compute(scene, want=["stability"])
        return
    if scene.family == "ring" and scene.settings["curvature"] * scene.length > 6.28 or scene.settings.get("closed"):
        summary = rods.compute(scene, want=["stability"]).summary  # the closed test (tests/simulate/test_closed_scenes.py)
        assert "critical_length" not in summary and summary["closed_stable"] is (summary["constrained_index"] == 0)
        return
    summary = rods.compute(scene, want=["stability"]).summary
    if summary["verdict"] != "equilibrium":
        assert "critical_length" not in summary  # nothing is computed past a failed verdict
        return
    assert summary["clamped_stable"] is (summary["critical_length"] is None)
    if summary["critical_length"] is not None:
        assert 0 < summary["critical_length"] <= scene.length
        assert summary["critical_length_error"] <= 1e-10 * summary["critical_length"]


def test_the_fig2_scenes_write_the_critical_length_and_the_stability_figure(tmp_path):
    from rods.cli import main

    assert main(["scene", str(SCENES / "fig2b.toml"), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "fig2b" / "summary.json").read_text())
    assert summary["critical_length"] == pytest.approx(30.8923059275, rel=1e-9)
    assert summary["conjugate_points"][0] == summary["critical_length"]
    assert (tmp_path / "fig2b" / "stability.png").read_bytes().startswith(b"\x89PNG")


def test_stability_refuses_a_missing_twisting_stiffness_by_name():
    text = GREENHILL_SCENE.replace('twisting = "0.7"\n', "")
    with pytest.raises(SceneError, match=r"\[rod\].*missing key 'twisting': stability needs C\(s\)"):
        rods.loads(text, "greenhill")


def test_a_closed_ring_gets_the_closed_test_not_the_clamped_one():
    summary = rods.compute(rods.load(SCENES / "twisted_ring.toml"), want=["stability"]).summary
    assert "clamped_stable" not in summary and summary["closed_stable"] is True


def test_a_non_positive_twisting_stiffness_is_refused_before_the_test_runs():
    """The Legendre condition (jac_legendre): C > 0 is proved on [0, L], not assumed."""
    scene = rods.loads(GREENHILL_SCENE.replace('twisting = "0.7"', 'twisting = "cos(s)"'), "greenhill")
    with pytest.raises(SceneError, match="twisting"):
        rods.compute(scene)


@pytest.mark.parametrize("name, twisting", [("lancret-nonfree", "1 + 0.3*sin(s)"), ("twisted_ring", None), ("fig2c", None)])
def test_a_rigid_rotation_of_the_equilibrium_solves_the_jacobi_equations(name, twisting):
    """w = a, delta x = a x x, delta F = a x F, delta M = a x M for a fixed axis a: on a loaded Lancret
    helix (F != 0), an open ring arc with its tension, and Fig. 2c; in Frenet components (n, b, t)."""
    text = (SCENES / f"{name}.toml").read_text()
    if twisting:
        text = text.replace("[rod]\n", f'[rod]\ntwisting = "{twisting}"\n', 1)
    text = text.replace("length = 25.132741228718345", "length = 20")  # an open arc of the ring
    scene = rods.loads(text, name)
    result = rods.compute(scene, want=["frenet-frame", "centerline", "force", "moment"])
    s = result.s
    frame = result["frenet-frame"].reshape(-1, 3, 3)  # rows t, n, b
    basis = numpy.stack([frame[:, 1], frame[:, 2], frame[:, 0]], axis=1)  # rows n, b, t
    axis = numpy.array([0.3, -0.5, 0.8])
    centre = result["centerline"].mean(axis=0)  # the rotation is about a point of the rod: delta x stays small
    space = [numpy.broadcast_to(axis, (s.size, 3)), numpy.cross(axis, result["centerline"] - centre),
             numpy.cross(axis, numpy.einsum("kij,ki->kj", basis, result["force"])),  # F from (n, b, t) to space
             numpy.cross(axis, result["moment"])]
    y = numpy.concatenate([numpy.einsum("kij,kj->ki", basis, v) for v in space], axis=1)
    matrix = stability.jacobi_matrix(scene, validate(scene)[1])(s)
    h = s[1] - s[0]
    rate = (y[:-4] - 8 * y[1:-3] + 8 * y[3:-1] - y[4:]) / (12 * h)  # fourth-order central differences
    residual = rate - numpy.einsum("kij,kj->ki", matrix[2:-2], y[2:-2])
    assert numpy.max(numpy.abs(residual)) <= 1e-6 * (1 + numpy.max(numpy.abs(y))), numpy.max(numpy.abs(residual), axis=0)


from hypothesis import given, strategies as st  # noqa: E402


@given(curvature=st.floats(0.05, 0.5), moment=st.floats(0.01, 0.2), bending=st.floats(0.5, 2.0), twisting=st.floats(0.3, 3.0))
def test_homogeneous_helices_agree_with_the_exponential_of_their_constant_matrix(curvature, moment, bending, twisting):
    """Any free-standing homogeneous helix (tau_F = M3 / B, F = 0): the first conjugate point from the
    Magnus search is a root of det of the kinematic block of expm(A s) (SciPy), and nothing earlier is."""
    from scipy.linalg import expm
    from scipy.optimize import brentq

    matrix = numpy_kernels.jacobi_matrix(bending, twisting, curvature, moment / bending, 0.0, 0.0, 0.0, moment)
    search = lambda points: numpy.broadcast_to(matrix, (numpy.size(points), 12, 12)).copy()
    length = 40.0 / numpy.hypot(curvature, moment / bending)
    found = stability.critical_length(search, length)

    def measure(s):
        clamped = expm(matrix * s)[:, 6:]
        return numpy.linalg.det(clamped[:6]) / numpy.sqrt(numpy.linalg.det(clamped.T @ clamped))

    grid = numpy.linspace(length / 40, length, 400)  # below L/40 the measure is rounding-sized (the clamped zero)
    values = numpy.array([measure(s) for s in grid])
    changes = numpy.nonzero(numpy.diff(numpy.sign(values)))[0]
    if found.critical_length is None:
        assert changes.size == 0
        return
    first = grid[changes[0]] if changes.size else None
    assert first is not None and first >= found.critical_length - 2 * (grid[1] - grid[0])  # no earlier sign change
    root = brentq(measure, found.critical_length * (1 - 1e-6), found.critical_length * (1 + 1e-6), xtol=1e-15)
    assert abs(root - found.critical_length) <= 1e-9 * root


@given(amplitude=st.floats(0.0, 0.6), scale=st.floats(0.3, 4.0))
def test_scaling_b_c_and_m3_together_leaves_the_critical_length_unchanged(amplitude, scale):
    """B, C, M3 -> lambda B, lambda C, lambda M3 with beta fixed is the same equilibrium, moments scaled: A's
    kinematic rows scale by 1/lambda against delta M, so the conjugate points stay where they are."""
    text = (SCENES / "fig2c.toml").read_text().replace('bending = "1 + 0.1*sin(0.04*s + 2)"', f'bending = "{scale!r}*(1 + {amplitude!r}*sin(0.04*s + 2))"')
    text = text.replace('twisting = "1"', f'twisting = "{scale!r}"').replace("torsional_moment = 0.05", f"torsional_moment = {0.05 * scale!r}")
    text = text.replace("initial_curvature = 0.22", "lancret_ratio = 4.8")
    base = (SCENES / "fig2c.toml").read_text().replace('bending = "1 + 0.1*sin(0.04*s + 2)"', f'bending = "1 + {amplitude!r}*sin(0.04*s + 2)"')
    base = base.replace("initial_curvature = 0.22", "lancret_ratio = 4.8")
    scaled = rods.compute(rods.loads(text, "scaled"), want=["stability"]).summary
    plain = rods.compute(rods.loads(base, "plain"), want=["stability"]).summary
    assert abs(scaled["critical_length"] - plain["critical_length"]) <= 1e-9 * plain["critical_length"]


def test_a_ring_arc_and_a_circular_helix_of_uniform_b_report_their_critical_lengths():
    arc = (SCENES / "twisted_ring.toml").read_text().replace("length = 25.132741228718345", "length = 20")
    ring = rods.compute(rods.loads(arc, "arc"), want=["stability"]).summary
    helix = rods.compute(rods.loads("""
[rod]
length = 80
bending = "1"
twisting = "1.3"
torsional_moment = 0.05
[solution]
family = "circular-helix"
curvature = 0.24
torsion = 0.05
[output]
want = ["stability"]
""", "uniform_helix"), want=["stability"]).summary
    for summary in (ring, helix):
        assert summary["verdict"] == "equilibrium" and summary["clamped_stable"] is (summary["critical_length"] is None)
    assert helix["critical_length"] is not None and helix["critical_length_error"] <= 1e-10 * helix["critical_length"]
    same = stability.critical_length(_helix_matrix(1.3), 80.0).critical_length  # tau_F = M3 / B: the free-standing helix
    assert abs(helix["critical_length"] - same) <= 1e-10 * same


def _unit_problem(name, scale):
    """(grouped row sums, per-block scales of every candidate unit) of a scene's A, its length times `scale`."""
    import dataclasses

    from simulate.families import fields
    from simulate.scene.schema import check

    scene = rods.load(SCENES / f"{name}.toml")
    scene = check(dataclasses.replace(scene, length=scene.length * scale))
    probe = stability.jacobi_matrix(scene, fields(scene))(numpy.linspace(0.0, scene.length, stability.PROBE))
    blocks = stability._blocks(probe.shape[-1])
    stiffness = 1 / numpy.max(numpy.abs(probe[:, blocks == 0][:, :, blocks == 3]))
    units = scene.length * 2.0 ** stability.LENGTH_GRID
    per_block = numpy.stack([numpy.ones_like(units), units, stiffness / units ** 2, stiffness / units], axis=1)
    return stability._grouped_row_sums(probe, blocks), per_block


@pytest.mark.parametrize("name", ["fig2b", "fig2c", "greenhill", "straight_twisted", "twisted_helix", "michell"])
@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_the_unit_chosen_from_windows_of_the_grid_is_the_one_the_whole_grid_gives(name, scale):
    """The norm is convex in the logarithm of the unit: evaluating it on every 8th unit and two windows finds
    the first unit within BALANCE of the least, as evaluating it on every unit does."""
    grouped, per_block = _unit_problem(name, scale)
    every = stability._worst_norms(grouped, per_block)
    first = int(numpy.argmax(every <= stability.BALANCE * every.min()))
    evaluated = []

    def norm_of(indices):
        evaluated.extend(indices)
        return stability._worst_norms(grouped, per_block[indices])

    assert stability._chosen_unit(norm_of, per_block.shape[0]) == (first, float(every[first]))
    assert len(set(evaluated)) < per_block.shape[0] / 2
