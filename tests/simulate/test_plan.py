"""Only what a scene asks for is computed: minimal plans, and C(s) untouched unless needed."""


from rods.cli import main
from simulate.scene.expressions import Profile
from simulate.plan import plan
from simulate.run import run
from simulate.scene.schema import load
from tests.simulate.scenes import variant


def test_curvature_alone_integrates_nothing(tmp_path):
    scene = load(variant(tmp_path, "fig2c", "k_only", {("output", "want"): ["curvature"]}))
    assert plan(scene) == ["curvature"]
    status, summary = run(scene, tmp_path / "out")
    assert status == 0 and set(summary["computed"]) == {"curvature"}
    assert sorted(p.name for p in (tmp_path / "out" / "k_only").iterdir()) == ["curvature.csv", "summary.json"]


def test_centerline_needs_the_turning_angle_alone_not_the_sampled_curvature_frame_or_force(tmp_path):
    scene = load(variant(tmp_path, "fig2c", "x_only", {("output", "want"): ["centerline"]}))
    assert plan(scene) == ["turning-angle", "centerline"]
    with_frame = load(variant(tmp_path, "fig2c", "x_frame", {("output", "want"): ["centerline", "frenet-frame"]}))
    assert plan(with_frame) == ["turning-angle", "centerline", "frenet-frame"]


def test_a_scene_without_twist_outputs_never_evaluates_C(tmp_path, monkeypatch):
    scene = load(variant(tmp_path, "straight_twisted", "no_twist", {("output", "want"): ["centerline"]}))
    assert scene.twisting is not None

    def refuse(*args, **kwargs):
        raise AssertionError("C(s) was evaluated")

    monkeypatch.setattr(scene.twisting, "__call__", refuse, raising=False)
    monkeypatch.setattr(Profile, "check_positive", lambda self, length: None if self is not scene.twisting else refuse())
    status, summary = run(scene, tmp_path / "out")
    assert status == 0 and "twist-density" not in summary["computed"]


def test_material_frame_brings_in_the_twist(tmp_path):
    scene = load(variant(tmp_path, "straight_twisted", "material", {("output", "want"): ["material-frame"]}))
    assert "twist-angle" in plan(scene) and "twist-density" in plan(scene)


def test_plan_flag_prints_and_writes_nothing(tmp_path, capsys):
    path = variant(tmp_path, "fig2b", "planned", {})
    assert main(["scene", str(path), "--plan", "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "turning-angle" in out and "evaluates: B" in out
    assert not (tmp_path / "out").exists()


def test_a_bad_scene_exits_3_with_the_message(tmp_path, capsys):
    path = variant(tmp_path, "fig2b", "bad", {("rod", "length"): -1})
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) == 3
    assert "scene bad.toml: [rod] length: must be positive" in capsys.readouterr().err
