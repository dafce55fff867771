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


# every change a caller can make with dataclasses.replace, and the same change written into the file
REPLACED = [
    ({"length": -5}, ("rod", "length"), -5, r"\[rod\] length: must be positive, got -5"),
    ({"length": float("inf")}, ("rod", "length"), float("inf"), r"\[rod\] length: inf is not a finite number"),
    ({"tolerance": -1}, ("output", "tolerance"), -1, r"\[output\] tolerance: must be positive"),
    ({"samples": 0}, ("output", "samples"), 0, r"\[output\] samples: must be between 2 and 10\^7, got 0"),
    ({"samples": 1}, ("output", "samples"), 1, r"\[output\] samples: must be between 2 and 10\^7, got 1"),
    ({"bending": "1 - s"}, ("rod", "bending"), "1 - s", r"\[rod\] bending: '1 - s': B is not positive"),
    ({"bending": 2j}, ("rod", "bending"), [2], r"\[rod\] bending: expected an expression in s"),
    ({"family": "ring"}, ("solution", "family"), "ring", r"\[solution\]: unknown key 'initial_curvature'"),
    ({"family": "ring", "settings": {"curvature": 0.1}}, ("solution", "initial_curvature"), None,
     r"\[rod\] bending: the ring family takes B\(s\)"),
    ({"family": "rign"}, ("solution", "family"), "rign", r"unknown family 'rign' \(did you mean 'ring'\?\)"),
    ({"want": ("centrline",)}, ("output", "want"), ["centrline"], r"unknown quantity 'centrline' \(did you mean 'centerline'\?\)"),
    ({"max_nodes": 10}, ("output", "max_nodes"), 10, r"\[output\] max_nodes: must be between 64"),
    ({"torsional_moment": "0.05"}, ("rod", "torsional_moment"), "0.05", r"\[rod\] torsional_moment: expected a number"),
]


@pytest.mark.parametrize("change, key, written, message", REPLACED, ids=[str(c[0]) for c in REPLACED])
def test_a_replaced_scene_is_refused_by_compute_with_the_command_lines_message(tmp_path, capsys, change, key, written, message):
    import dataclasses

    from tests.simulate.scenes import variant

    scene = rods.load(SHIPPED / "fig2c.toml")
    with pytest.raises(rods.SceneError, match=message) as raised:
        rods.compute(dataclasses.replace(scene, **change), want=["curvature"] if "want" not in change else None)
    edits = {key: written} if "settings" not in change else {key: written, ("solution", "family"): "ring",
                                                                 ("solution", "curvature"): 0.1}
    path = variant(tmp_path, "fig2c", "fig2c", edits)
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) == 3
    printed = capsys.readouterr().err.strip()
    if "bending" not in change or change["bending"] != 2j:  # TOML has no complex numbers; the file says [2]
        assert printed == f"rods scene: {raised.value}"  # one validation: the very message
    assert not (tmp_path / "out").exists()


def test_a_replaced_scene_computes_what_the_same_file_computes(tmp_path):
    import dataclasses

    from tests.simulate.scenes import variant

    scene = rods.load(SHIPPED / "fig1.toml")
    name, value = next(iter(scene.parameters.items()))
    replaced = dataclasses.replace(scene, parameters={**{k: 1 for k in ()}, name: 0.25}, samples=50)
    written = rods.load(variant(tmp_path, "fig1", "fig1", {("parameters", name): 0.25, ("output", "samples"): 50}))
    a, b = rods.compute(replaced, want=["curvature"]), rods.compute(written, want=["curvature"])
    assert numpy.array_equal(a["curvature"], b["curvature"]) and a.s.size == 50
    assert not numpy.array_equal(a["curvature"], rods.compute(dataclasses.replace(scene, samples=50), want=["curvature"])["curvature"])


def test_compute_takes_a_path_and_says_what_it_wants_otherwise():
    by_path = rods.compute(str(SHIPPED / "fig2b.toml"), want=["curvature"])
    by_scene = rods.compute(rods.load(SHIPPED / "fig2b.toml"), want=["curvature"])
    assert numpy.array_equal(by_path["curvature"], by_scene["curvature"])
    assert rods.compute(SHIPPED / "fig2b.toml", want=["curvature"]).summary["scene"] == "fig2b"
    with pytest.raises(TypeError, match="compute wants a Scene .* or a scene file's path, got dict"):
        rods.compute({"rod": {}})
    with pytest.raises(rods.SceneError, match="nowhere.toml: file not found"):
        rods.compute("nowhere.toml")


def test_stability_is_reachable_from_the_result_and_the_error_is_listed():
    result = rods.compute(rods.load(SHIPPED / "fig2c.toml"), want=["stability"])
    found = result["stability"]
    assert "stability" in result and found.critical_length == result.summary["critical_length"]
    assert found.error == result.summary["critical_length_error"] and 0 < found.critical_length < 130
    assert "stability" not in rods.compute(rods.load(SHIPPED / "fig2c.toml"), want=["curvature"])
    with pytest.raises(KeyError, match=r"'curvatur' was not computed \(did you mean 'curvature'\?\); computed: stability"):
        result["curvatur"]
    assert "SceneError" in dir(rods) and "SceneError" in rods.__all__ and issubclass(rods.SceneError, ValueError)


def test_compute_given_scene_text_instead_of_a_path_says_to_use_loads():
    text = (SHIPPED / "fig2b.toml").read_text()
    for given in (text, "[rod]", '[rod]\nlength = 1'):
        with pytest.raises(rods.SceneError, match=r"looks like scene text, not a file's path: read text with rods\.loads") as raised:
            rods.compute(given)
        assert len(str(raised.value)) < 160 and "file not found" not in str(raised.value)
    with pytest.raises(rods.SceneError, match=r"looks like scene text"):
        rods.load(text)
    assert rods.compute(rods.loads(text, "fig2b.toml"), want=["curvature"]).s.size == 1301


def test_numpy_numbers_and_arrays_are_the_numbers_they_are():
    import dataclasses

    scene = rods.load(SHIPPED / "fig2a.toml")
    python = dict(samples=120, length=40.0, tolerance=float(numpy.float32(1e-8)), torsional_moment=0.05,
                  initial_position=(1.0, -2.0, 0.5), initial_frame={"tangent": [0.0, 1.0, 0.0], "normal": [0, 0, 1]})
    given = dict(samples=numpy.int64(120), length=numpy.float32(40.0), tolerance=numpy.float32(1e-8),
                 torsional_moment=numpy.float64(0.05), initial_position=numpy.array([1.0, -2.0, 0.5]),
                 initial_frame={"tangent": numpy.array([0.0, 1.0, 0.0]), "normal": (0, numpy.int32(0), 1)})
    by_numpy = rods.compute(dataclasses.replace(scene, **given), want=["centerline"])
    by_python = rods.compute(dataclasses.replace(scene, **python), want=["centerline"])
    assert by_numpy.s.size == 120 and numpy.array_equal(by_numpy["centerline"], by_python["centerline"])
    assert numpy.allclose(by_numpy["centerline"][0], [1.0, -2.0, 0.5], rtol=0, atol=1e-15)
    assert not numpy.array_equal(by_numpy["centerline"], rods.compute(dataclasses.replace(
        scene, **{**python, "initial_frame": None}), want=["centerline"])["centerline"])  # the frame was used
    fig1 = rods.load(SHIPPED / "fig1.toml")
    name = next(iter(fig1.parameters))
    for numbers, plain in [({"parameters": {name: numpy.float32(0.25)}}, {"parameters": {name: 0.25}}),
                           ({"bending": numpy.int64(2), "samples": numpy.uint16(50)}, {"bending": 2, "samples": 50})]:
        a = rods.compute(dataclasses.replace(fig1, **numbers), want=["curvature"])["curvature"]
        assert numpy.array_equal(a, rods.compute(dataclasses.replace(fig1, **plain), want=["curvature"])["curvature"])


BAD_NUMPY = [
    ({"samples": numpy.float64("nan")}, r"\[output\] samples: nan is not a finite number"),
    ({"length": numpy.float32("inf")}, r"\[rod\] length: inf is not a finite number"),
    ({"samples": numpy.float64(3.5)}, r"\[output\] samples: expected a whole number, got 3.5"),
    ({"initial_position": numpy.zeros(2)}, r"initial_position: expected a list of three numbers"),
    ({"initial_position": numpy.zeros((3, 1))}, r"initial_position: expected a number, got \[0.0\]"),
    ({"initial_frame": {"tangent": numpy.zeros(3), "normal": [0, 0, 1]}}, r"initial_frame.tangent: is zero: it must give a direction"),
    ({"initial_frame": {"tangent": [1, 0, 0], "normal": numpy.array([2, 0, 0])}}, r"initial_frame.normal: must not be parallel"),
    ({"initial_frame": {"tangent": [1, 0, 0]}}, r"initial_frame: needs both tangent and normal"),
    ({"initial_frame": {"tangent": [1, 0, 0], "normal": [0, 1, 0], "binormal": [0, 0, 1]}}, r"initial_frame: unknown key 'binormal'"),
    ({"initial_frame": [1, 0, 0]}, r"initial_frame: expected a table with keys tangent and normal, got a list"),
    ({"torsional_moment": numpy.bool_(True)}, r"torsional_moment: expected a number, got True"),
]


@pytest.mark.parametrize("change, message", BAD_NUMPY, ids=[str(c) for c, _ in BAD_NUMPY])
def test_numpy_values_are_refused_as_a_files_values_are(change, message):
    import dataclasses

    with pytest.raises(rods.SceneError, match=message):
        rods.compute(dataclasses.replace(rods.load(SHIPPED / "fig2a.toml"), **change), want=["centerline"])
