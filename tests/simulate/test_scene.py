"""Scene validation: every problem names the file, the table, the key and what is wrong."""
import pytest

from simulate.scene.errors import SceneError
from simulate.scene.schema import load
from simulate.run import run
from tests.simulate.scenes import SHIPPED, variant


def _error(path):
    with pytest.raises(SceneError) as caught:
        scene = load(path)
        run(scene, path.parent / "out")
    return str(caught.value)


def test_every_shipped_scene_loads():
    names = sorted(p.stem for p in SHIPPED.glob("*.toml"))
    assert {"fig1", "fig2a", "fig2b", "fig2c", "twisted_ring", "straight_twisted",
            "circular_helix_counterexample", "dna_ring"} <= set(names)
    for path in SHIPPED.glob("*.toml"):
        load(path)


def test_a_typo_in_a_key_suggests_the_nearest(tmp_path):
    path = variant(tmp_path, "fig2b", "typo", {("rod", "bendng"): "1", ("rod", "bending"): None})
    message = _error(path)
    assert "scene typo.toml: [rod]" in message and "unknown key 'bendng'" in message and "did you mean 'bending'" in message


def test_a_typo_in_a_wanted_quantity_suggests_the_nearest(tmp_path):
    message = _error(variant(tmp_path, "fig2b", "want", {("output", "want"): ["centreline"]}))
    assert "[output] want" in message and "did you mean 'centerline'" in message


def test_a_missing_key_is_named(tmp_path):
    message = _error(variant(tmp_path, "fig2b", "missing", {("rod", "length"): None}))
    assert "[rod]" in message and "missing key 'length'" in message


def test_a_wrong_type_is_named(tmp_path):
    message = _error(variant(tmp_path, "fig2b", "type", {("rod", "length"): "long"}))
    assert "[rod] length" in message and "expected a number" in message


def test_nan_and_infinite_parameters_are_refused(tmp_path):
    path = tmp_path / "nan.toml"
    path.write_text((SHIPPED / "fig1.toml").read_text().replace("pi_over_10 = 0.3141592653589793", "pi_over_10 = nan"))
    assert "[parameters] pi_over_10" in _error(path) and "not a finite number" in _error(path)


def test_a_stiffness_that_is_not_positive_says_where(tmp_path):
    message = _error(variant(tmp_path, "fig2b", "soft", {("rod", "bending"): "1 - s"}))
    assert message.startswith("scene soft.toml: [rod] bending: '1 - s': B is not positive on [0, 130]")
    assert "first at s = 1," in message


def test_twist_outputs_without_twisting_stiffness_are_refused(tmp_path):
    message = _error(variant(tmp_path, "fig1", "twist", {("output", "want"): ["twist-density"]}))
    assert "missing key 'twisting'" in message


def test_an_unknown_family_suggests_the_nearest(tmp_path):
    message = _error(variant(tmp_path, "fig2b", "family", {("solution", "family"): "generalised-helix"}))
    assert "did you mean 'generalized-helix'" in message


def test_a_file_that_is_not_toml_is_named(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[rod\nlength = 3")
    assert _error(path).startswith("scene broken.toml: not valid TOML")
