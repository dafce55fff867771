"""Rods 10^4 and 10^5 long (hundreds to thousands of turns): frames stay orthonormal, end points accurate."""
import numpy
import pytest

from bench.methods import initial_frame, spectral_adaptive
from bench.problems import problem
from simulate.solvers import magnus

from .cases import end_point, reference_point, scene

PROFILES = {"constant": "1", "linear": "1 + 0.007*s"}  # both have closed-form end points (the references)
TOLERANCE = 1e-6


def _rod(folder, profile, length, want=("centerline",), samples=2):
    return scene(folder, f"long_{profile}_{int(length)}", {"length": length, "bending": PROFILES[profile], "torsional_moment": 0.05},
                 {"family": "generalized-helix", "initial_curvature": 0.24},
                 {"want": list(want), "samples": samples, "tolerance": TOLERANCE})


@pytest.mark.parametrize("length", [1e4, 1e5])
@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_the_spectral_centerline_of_a_long_rod_meets_its_tolerance(tmp_path, profile, length, achieved):
    loaded = _rod(tmp_path, profile, length)
    exact, reference_error = reference_point(loaded, digits=30, check=False)
    assert reference_error < 1e-20
    shape = spectral_adaptive(problem(loaded), TOLERANCE)[0]
    achieved(f"spectral x(L), {profile} B, L = {length:g}", float(numpy.max(numpy.abs(shape - exact))), TOLERANCE)


@pytest.mark.parametrize("profile, length", [("constant", 1e4), ("linear", 1e4), ("constant", 1e5)])
def test_the_magnus_frames_of_a_long_rod_stay_orthonormal_and_its_end_point_accurate(tmp_path, profile, length, achieved):
    loaded = _rod(tmp_path, profile, length)
    exact, _ = reference_point(loaded, digits=30, check=False)
    rod = problem(loaded)
    path = magnus.integrate(rod.curvature, rod.torsion, length, int(length / 0.1), initial_frame(rod.axis_angle),
                            [rod.initial_radius, 0.0, 0.0], keep=False)
    achieved(f"Magnus orthonormality, {profile} B, L = {length:g}", path.orthonormality, 1e-12)
    achieved(f"Magnus x(L), h = 0.1, {profile} B, L = {length:g}", float(numpy.max(numpy.abs(path.positions[-1] - exact))), TOLERANCE)


def test_a_scene_on_a_long_rod_reports_an_orthonormal_frame_and_meets_its_tolerance(tmp_path, achieved):
    loaded = _rod(tmp_path, "constant", 1e5, want=("centerline", "frenet-frame"), samples=20001)
    status, summary, ours = end_point(tmp_path, loaded)
    assert status == 0 and summary["warnings"] == []
    exact, _ = reference_point(loaded, digits=30, check=False)
    achieved("scene frame orthonormality, L = 1e5", summary["computed"]["frenet-frame"]["error_estimate"], 1e-12)
    achieved("scene x(L), L = 1e5", float(numpy.max(numpy.abs(ours - exact))), TOLERANCE)
    assert summary["computed"]["centerline"]["error_estimate"] <= TOLERANCE
