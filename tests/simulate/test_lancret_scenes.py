"""The lancret family: both shipped scenes at rounding level, |F| constant, the admissible interval, refusals."""
import math

import numpy
import pytest

from rods.cli import main
from simulate.solvers import magnus
from simulate.compute import compute
from simulate.families import fields
from simulate.scene.schema import load
from tests.simulate.scenes import SHIPPED, variant


@pytest.mark.parametrize("name", ["lancret-nonfree", "lancret-untwisted"])
def test_the_shipped_branch_scenes_are_equilibria_at_rounding_level_with_a_force_of_one_size(name):
    result = compute(load(SHIPPED / f"{name}.toml"))
    summary = result.summary
    scale = max(1.0, float(numpy.max(numpy.abs(fields(load(SHIPPED / f"{name}.toml")).bending(result.s)))))
    assert summary["residual_max"] < 1e-14 * scale and summary["warnings"] == []
    assert summary["force_magnitude_spread"] < 1e-13 * summary["force_max"]
    assert summary["force_max"] == pytest.approx(summary["constants"]["force_magnitude"], rel=1e-12)
    assert summary["force_max"] > 1e-3  # not free standing
    assert result["curvature"] == pytest.approx(summary["constants"]["lancret_ratio"] * result["torsion"], rel=1e-14)


def test_the_centerline_agrees_with_a_magnus_frenet_serret_integration():
    scene = load(SHIPPED / "lancret-nonfree.toml")
    family = fields(scene)
    a = family.axis_angle
    frame = numpy.column_stack([[0, math.sin(a), math.cos(a)], [-1, 0, 0], [0, -math.cos(a), math.sin(a)]])
    path = magnus.integrate(family.curvature, family.torsion, scene.length, 8000, frame, [family.initial_radius, 0, 0])
    ours = compute(scene, want=["centerline"])["centerline"][-1]
    assert numpy.max(numpy.abs(path.positions[-1] - ours)) < 1e-7


def test_without_torsional_moment_the_torsion_follows_b_to_minus_two_thirds():
    scene = load(SHIPPED / "lancret-untwisted.toml")
    result = compute(scene, want=["torsion"])
    bending = fields(scene).bending(result.s)
    ratio = result["torsion"] * bending ** (2 / 3)
    assert numpy.ptp(ratio) < 1e-12 * ratio[0] and scene.torsional_moment == 0


def test_the_admissible_interval_is_reported_and_a_rod_beyond_it_is_refused(tmp_path, capsys):
    summary = compute(load(SHIPPED / "lancret-nonfree.toml"), want=["curvature"]).summary
    (low, high), = summary["admissible_interval"]
    assert low < 0 < 40 < high
    long = variant(tmp_path, "lancret-nonfree", "long", {("rod", "length"): math.ceil(high) + 1})
    assert main(["scene", str(long), "--out", str(tmp_path / "out")]) == 3
    err = capsys.readouterr().err
    assert "positive only for s in" in err and "inner branch" in err and f"{high:.6g}" in err


@pytest.mark.parametrize("changes, named", [
    ({("solution", "D"): 0.1}, "[solution] D"),
    ({("rod", "bending"): "1"}, "[rod] bending"),
    ({("solution", "branch"): "middle"}, "[solution] branch"),
    ({("solution", "lambda"): -1.0}, "[solution] lambda"),
    ({("rod", "torsional_moment"): 0.0}, "[solution] branch"),  # the inner branch needs M3 > 0
])
def test_a_wrong_branch_scene_is_refused_naming_the_key(tmp_path, capsys, changes, named):
    path = variant(tmp_path, "lancret-nonfree", "wrong", changes)
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) == 3
    assert named in capsys.readouterr().err
