"""Names read as written (no Unicode folding), files read only where the scene may read them and
never echoed, a byte-order mark accepted, a noisy target fitted to its noise level."""
import math

import numpy
import pytest

import rods
from rods.cli import main
from simulate import sweep
from simulate.scene.errors import SceneError
from simulate.solvers.elastica import fit_target
from tests.simulate.test_elastica import _scene_text

PLANAR = """
[rod]
length = 10
bending = "{bending}"

[parameters]
{parameters}

[solution]
family = "planar"
initial_curvature = 1

[output]
want = ["curvature"]
"""


@pytest.mark.parametrize("bending, parameters, message", [
    ("1 + 0.1*\uff53", "", r"'1 \+ 0\.1\*\uff53': the character '\uff53' \(U\+FF53\) at position 9 is not ASCII, "
                          r"which Python reads as 's'"),
    ("1 + \ufb01", "fi = 0.5\n\"\ufb01\" = 0.1", r"\[parameters\] \ufb01: a parameter name must be ASCII: .*reads it as 'fi'"),
    ("1 + x", "\"\uff53\" = 0.1\nx = 1", r"\[parameters\] \uff53: a parameter name must be ASCII: .*reads it as 's'"),
    ("1 + \u0430", "\"\u0430\" = 0.1", r"\[parameters\] \u0430: a parameter name must be ASCII: '\u0430' holds '\u0430' \(U\+0430\)"),
])
def test_a_name_python_would_fold_is_refused_by_name(bending, parameters, message):
    with pytest.raises(SceneError, match=message):
        rods.loads(PLANAR.format(bending=bending, parameters=parameters), "u.toml")


def test_the_folded_names_are_refused_on_a_replaced_scene_too():
    import dataclasses

    scene = rods.loads(PLANAR.format(bending="1 + 0.1*s", parameters="fi = 0.5"), "u.toml")
    with pytest.raises(SceneError, match="must be ASCII"):
        rods.compute(dataclasses.replace(scene, parameters={"\ufb01": 0.1, "fi": 0.5}))
    with pytest.raises(SceneError, match="is not ASCII, which Python reads as 'fi'"):
        rods.compute(dataclasses.replace(scene, bending="1 + \ufb01"))


# --- target_csv ----------------------------------------------------------------------------------

def _target(length=40, noise=None, seed=5, count=401):
    s = numpy.linspace(0, length, count)
    k = 0.3 + 0.1 * numpy.cos(2 * numpy.pi * s / 10.5)
    if noise is not None:
        k = k + numpy.random.default_rng(seed).uniform(-noise, noise, s.size)
    return s, k, "s,kF\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(s, k))


SECRET = "s,kF\nsecret-first-line,42\n"


@pytest.mark.parametrize("where", ["outside", "absolute", "link"])
def test_a_target_outside_the_scenes_folder_is_refused_and_never_echoed(tmp_path, where):
    home = tmp_path / "scenes"
    home.mkdir()
    (tmp_path / "private.csv").write_text(SECRET)
    name = {"outside": "../private.csv", "absolute": str(tmp_path / "private.csv"), "link": "linked.csv"}[where]
    if where == "link":
        (home / "linked.csv").symlink_to(tmp_path / "private.csv")
    text = _scene_text(40).replace('"target.csv"', repr(name).replace("'", '"'))
    with pytest.raises(SceneError, match="lies outside the scene's folder") as refused:
        rods.loads(text, home / "design.toml")
    assert "secret" not in str(refused.value) and "42" not in str(refused.value)
    # allowed explicitly: read, and the bad row is named without its content
    with pytest.raises(SceneError, match="data row 1: expected two numbers s,kF, found a field that is not") as read:
        rods.loads(text, home / "design.toml", allowed_folders=[tmp_path])
    assert "secret" not in str(read.value)


def test_a_header_that_is_not_s_kf_is_refused_without_its_content(tmp_path):
    (tmp_path / "target.csv").write_text("password,hunter2\n0,1\n")
    with pytest.raises(SceneError, match="header must be s,kF") as refused:
        rods.loads(_scene_text(40), tmp_path / "design.toml")
    assert "hunter2" not in str(refused.value) and "password" not in str(refused.value)


def test_allow_files_lets_the_command_line_read_another_folder(tmp_path, capsys):
    (tmp_path / "data").mkdir()
    (tmp_path / "scenes").mkdir()
    (tmp_path / "data" / "target.csv").write_text(_target()[2])
    scene = tmp_path / "scenes" / "design.toml"
    scene.write_text(_scene_text(40).replace('"target.csv"', '"../data/target.csv"'))
    assert main(["design", str(scene), "--out", str(tmp_path / "out")]) == 3
    assert "lies outside the scene's folder" in capsys.readouterr().err
    assert main(["design", str(scene), "--out", str(tmp_path / "out"), "--allow-files", str(tmp_path / "data")]) == 0
    assert (tmp_path / "out" / "design" / "stiffness.csv").is_file()


def test_a_target_in_a_subfolder_or_with_a_byte_order_mark_reads_as_the_plain_one(tmp_path):
    (tmp_path / "sub").mkdir()
    text = _target()[2]
    (tmp_path / "target.csv").write_text(text)
    (tmp_path / "sub" / "target.csv").write_bytes(b"\xef\xbb\xbf" + text.encode())
    plain = rods.compute(rods.loads(_scene_text(40), tmp_path / "plain.toml"))
    marked = rods.compute(rods.loads(_scene_text(40).replace('"target.csv"', '"sub/target.csv"'), tmp_path / "marked.toml"))
    assert numpy.array_equal(plain["stiffness"], marked["stiffness"])


def test_a_sweep_reads_the_target_beside_its_scene_from_any_folder(tmp_path, monkeypatch):
    (tmp_path / "scenes").mkdir()
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "scenes" / "target.csv").write_text(_target()[2])
    scene = tmp_path / "scenes" / "design.toml"
    scene.write_text(_scene_text(40).replace("samples = 801", "samples = 101"))
    monkeypatch.chdir(tmp_path / "elsewhere")
    table, _ = sweep.run_sweep(sweep.study(scene, ["output.samples=101,102"]), "out", workers=1)
    assert [row["status"] for row in table] == ["ok", "ok"]


def test_a_noisy_target_is_fitted_to_its_noise_level_and_says_so(tmp_path):
    noise = 1e-3  # uniform on [-noise, noise]: standard deviation noise / sqrt(3); every sample >= 0.199
    s, k, text = _target(noise=noise)
    assert k.min() >= 0.19
    (tmp_path / "target.csv").write_text(text)
    result = rods.compute(rods.loads(_scene_text(40), tmp_path / "noisy.toml"))
    constants, spread = result.summary["constants"], noise / math.sqrt(3)
    assert 0.5 * spread < constants["fit_noise"] < 2 * spread  # the noise level, estimated
    [warning] = result.summary["warnings"]
    assert warning.startswith(f"target_csv: no Chebyshev fit meets {constants['fit_tolerance']:.3g} at every sample") and f"scatter by about {constants['fit_noise']:.3g}" in warning
    truth = 0.3 + 0.1 * numpy.cos(2 * numpy.pi * result.s / 10.5)
    assert numpy.max(numpy.abs(result["stiffness"][:, 1] - truth)) < 3 * spread  # k_F follows the curve, not the noise
    assert result["stiffness"][:, 0].min() > 0


def test_a_clean_target_meets_the_fit_tolerance_and_carries_no_noise():
    s, k, _ = _target()
    fit = fit_target(list(zip(s, k)), 40.0, 1e-8)
    assert fit.residual <= 1e-8 and fit.noise == 0
    noisy = fit_target(list(zip(s, k + numpy.random.default_rng(2).normal(0, 1e-4, s.size))), 40.0, 1e-8)
    assert noisy.residual > 1e-8 and 0.5e-4 < noisy.noise < 2e-4  # a normal scatter of 1e-4
    assert noisy.degree < fit.degree + 10  # the noise is not chased up to degree n/2
