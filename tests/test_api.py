"""The Python API: load/loads/compute, without touching the disk, and `rods scene` agreeing with it."""
import numpy
import pytest

import rods
from rods.cli import main
from tests.simulate.scenes import SHIPPED


def test_compute_returns_samples_arrays_and_the_summary_without_writing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scene = rods.load(SHIPPED / "fig2c.toml")
    result = rods.compute(scene, want=["centerline", "curvature", "force"])
    assert result.s.shape == (1301,) and result["centerline"].shape == (1301, 3)
    assert result["curvature"].shape == (1301,) and result["force"].shape == (1301, 3)
    assert result.summary["verdict"] == "equilibrium" and set(result.summary["computed"]) >= {"centerline", "curvature"}
    assert "torsion" not in result and list(tmp_path.iterdir()) == []
    with pytest.raises(KeyError, match="'torsion' was not computed"):
        result["torsion"]


def test_loads_takes_text_and_scene_writes_what_compute_returns(tmp_path):
    text = (SHIPPED / "fig2b.toml").read_text()
    scene = rods.loads(text, "mine.toml")
    result = rods.compute(scene, want=["centerline"])
    path = tmp_path / "mine.toml"
    path.write_text(text.replace('"figure"', '"centerline"'))
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) == 0
    written = numpy.loadtxt(tmp_path / "out" / "mine" / "centerline.csv", delimiter=",", skiprows=1)
    assert numpy.array_equal(written[:, 1:], result["centerline"]) and numpy.array_equal(written[:, 0], result.s)


def test_bad_input_raises_the_scene_error_with_its_message():
    with pytest.raises(rods.SceneError, match=r"\[rod\] length"):
        rods.loads('[rod]\nlength = "long"\nbending = "1"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
                   '[output]\nwant = ["curvature"]')
    with pytest.raises(rods.SceneError, match="unknown quantity 'centreline'"):
        rods.compute(rods.load(SHIPPED / "fig2b.toml"), want=["centreline"])
