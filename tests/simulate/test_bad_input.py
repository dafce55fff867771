"""Bad input ends in a clear refusal (exit 3, file/table/key named), never in "ok" with a wrong number."""
import json
import os
import pathlib
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy
import pytest

from rods.cli import main
from simulate.compute import compute
from simulate.scene.errors import SceneError
from simulate.scene.schema import load, loads
from tests.simulate.scenes import SHIPPED, variant

ROOT = Path(__file__).resolve().parents[2]


def _refusal(path, capsys, *extra):
    code = main(["scene", str(path), "--out", str(Path(path).parent / "out"), *extra])
    err = capsys.readouterr().err
    assert code == 3, err
    assert "Traceback" not in err
    return err


def strict_json(text):
    def refuse(constant):
        raise ValueError(f"{constant} in JSON")
    return json.loads(text, parse_constant=refuse)


# 1. positivity proved on [0, L], not sampled

@pytest.mark.parametrize("bending, same, where", [
    # a negative dip between any 4001 samples
    ("1 - 1.5*exp(-((s - 50.0005)/1e-4)**2)", lambda s: 1 - 1.5 * numpy.exp(-((s - 50.0005) / 1e-4) ** 2), 50.0004),
    # touches zero (a squared factor: 1 + cos = 2 cos^2)
    ("0.5*(1 + cos(0.1*s))", lambda s: 0.5 * (1 + numpy.cos(0.1 * s)), 31.4159),
])
def test_a_stiffness_that_fails_between_samples_is_refused_where_it_fails(tmp_path, capsys, bending, same, where):
    assert same(numpy.linspace(0, 130, 4001)).min() > 0  # a sampled check would have passed it
    err = _refusal(variant(tmp_path, "fig2c", "dip", {("rod", "bending"): bending}), capsys)
    assert "[rod] bending" in err
    assert "B is not positive on [0, 130]" in err or "B could not be proved positive on [0, 130]" in err
    located = err.split("first at s = " if "first at" in err else "near s = ")[1].split()[0].rstrip(",")
    assert abs(float(located) - where) < 1e-3


def test_a_twisting_stiffness_that_dips_below_zero_is_refused_when_it_is_used(tmp_path, capsys):
    dip = "1 - 2*exp(-((s - 3.00002)/1e-5)**2)"
    used = variant(tmp_path, "straight_twisted", "twist", {("rod", "twisting"): dip, ("output", "want"): ["twist-density"]})
    err = _refusal(used, capsys)
    assert "[rod] twisting" in err and "C is not positive" in err
    unused = variant(tmp_path, "straight_twisted", "unused", {("rod", "twisting"): dip, ("output", "want"): ["centerline"]})
    assert main(["scene", str(unused), "--out", str(tmp_path / "out")]) == 0


# 2. error estimates are magnitudes: a mirror image has the same estimate and warnings

@pytest.mark.parametrize("tolerance", [1e-10, 1e-15])
def test_a_left_handed_helix_is_the_mirror_image_with_the_same_estimate(tmp_path, tolerance):
    right = load(variant(tmp_path, "fig2c", "right", {("output", "tolerance"): tolerance}))
    left = load(variant(tmp_path, "fig2c", "left", {("rod", "torsional_moment"): -0.05, ("output", "tolerance"): tolerance}))
    a, b = compute(right, want=["centerline"]), compute(left, want=["centerline"])
    mirrored = a["centerline"] * numpy.array([1, -1, 1])
    assert numpy.max(numpy.abs(b["centerline"] - mirrored)) < 1e-9
    ea, eb = (r.summary["computed"]["centerline"]["error_estimate"] for r in (a, b))
    # measured roundings (float64 against extended precision) differ between mirror images, not their size
    assert ea > 0 and eb > 0 and 0.5 < ea / eb < 2
    assert len(a.summary["warnings"]) == len(b.summary["warnings"]) == (1 if tolerance < 1e-12 else 0)
    strict = [main(["scene", str(p), "--strict", "--out", str(tmp_path / "o")]) for p in (right.path, left.path)]
    assert strict == ([1, 1] if tolerance < 1e-12 else [0, 0])


# 3. profiles not smooth enough for what is asked

@pytest.mark.parametrize("bending, length, want, named", [
    ("1 + 0.1*abs(s - 5)", 130, "force", r"B' (is not|could not be proved) finite on \[0, 130\] \((first at|near) s = 5\b"),
    ("1 + sqrt(s)", 130, "residual", r"B' is not finite on \[0, 130\] \(first at s = 0\b"),
    ("exp(s/10)", 10000, "residual", r"B is not positive on \[0, 10000\] \(first at s = 69\d\d"),
    ("1 + 0.1*tan(s/50)", 130, "curvature", r"B is not positive on \[0, 130\] \(first at s = 78.5"),
])
def test_a_profile_not_smooth_enough_is_refused_naming_the_quantity_and_point(tmp_path, capsys, bending, length, want, named):
    path = variant(tmp_path, "fig2c", "rough", {("rod", "bending"): bending, ("rod", "length"): length,
                                                ("output", "want"): [want]})
    assert re.search(named, _refusal(path, capsys))


def test_a_kink_is_fine_where_only_the_centerline_is_asked(tmp_path):
    path = variant(tmp_path, "fig2c", "kink", {("rod", "bending"): "1 + 0.1*abs(s - 5)", ("output", "want"): ["centerline"],
                                               ("output", "tolerance"): 1e-8})
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) in (0, 1)
    strict_json((tmp_path / "out" / "kink" / "summary.json").read_text())



# 4. every user mistake is exit 3 naming file, table and key

@pytest.mark.parametrize("text, named", [
    ('[rod]\nlength = 1\nbending = "1"\n[solution]\nfamily = ["planar"]\n[output]\nwant = ["curvature"]', "[solution] family"),
    ('[rod]\nlength = 1\nbending = "1"\n[solution]\nfamily = {a = 1}\n[output]\nwant = ["curvature"]', "[solution] family"),
    ('parameters = 3\n[rod]\nlength = 1\n[solution]\nfamily = "planar"\n[output]\nwant = ["curvature"]', "[parameters] must be a table"),
    ('[rod]\nlength = 1\nbending = "1"\n[solution]\nfamily = "planar"\nexpect = [1]\n[output]\nwant = ["curvature"]', "[solution] expect"),
    ('[rod]\nlength = 1\nbending = "1"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n[output]\nwant = [["x"]]', "[output] want"),
    ('[rod]\nlength = 1\nbending = ["1"]\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n[output]\nwant = ["curvature"]', "[rod] bending"),
    ('[rod]\nlength = 1\nbending = "1"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
     'initial_frame = {tangent = [0, 0, 0], normal = [1, 0, 0]}\n[output]\nwant = ["centerline"]', "initial_frame.tangent"),
    ('[rod]\nlength = 1\nbending = "1"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
     'initial_frame = {tangent = [1, 0, 0], normal = [2, 0, 0]}\n[output]\nwant = ["centerline"]', "initial_frame.normal"),
    ('[rod]\nlength = 1\nbending = "' + "+".join(["1"] * 600) + '"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
     '[output]\nwant = ["curvature"]', "nested more than"),
    ('[rod]\nlength = 1\nbending = "((10**64)**64)**64"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
     '[output]\nwant = ["curvature"]', "overflows"),
    ('[rod]\nlength = 1\nbending = "1 + exp(exp(exp(exp(s + 10))))"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
     '[output]\nwant = ["curvature"]', "B is not positive"),
    ('[rod]\nlength = 10\nbending = "1"\n[solution]\nfamily = "planar"\nmoment_constant = 0.0\n'
     '[output]\nwant = ["curvature"]', "[solution] moment_constant: must be positive"),
    ('[rod]\nlength = 100\nbending = "2 + ' + "*".join(f"sin({k}*s)" for k in range(1, 15)) + '"\n[solution]\n'
     'family = "planar"\ninitial_curvature = 1\n[output]\nwant = ["residual"]', "grows to more than 5000 operations"),
    ('[rod]\nlength = 1e9\nbending = "1 + 0.1*sin(s)"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
     '[output]\nwant = ["centerline"]', "node budget [output] max_nodes"),
    ('[rod]\nlength = 10\nbending = "1"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
     '[output]\nwant = ["frenet-frame", "centerline", "force"]\nsamples = 9000000', "memory budget"),
])
def test_a_wrong_value_anywhere_is_exit_3_naming_file_table_and_key(tmp_path, capsys, text, named):
    path = tmp_path / "wrong.toml"
    path.write_text(text)
    started = time.perf_counter()
    err = _refusal(path, capsys)
    assert err.startswith("rods scene: scene wrong.toml") and named in err
    assert time.perf_counter() - started < 30


def test_a_file_that_is_not_utf8_or_is_a_folder_is_named(tmp_path, capsys):
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"[rod]\nlength = 1\n\xff\xfe")
    assert "not UTF-8" in _refusal(binary, capsys)
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    assert "is a folder" in _refusal(folder, capsys)


def test_one_bad_file_among_several_is_reported_and_the_others_run(tmp_path, capsys):
    bad = variant(tmp_path, "fig2b", "bad", {("rod", "length"): -1})
    good = variant(tmp_path, "fig2b", "good", {("output", "want"): ["curvature"]})
    assert main(["scene", str(bad), str(good), "--out", str(tmp_path / "out")]) == 3
    assert (tmp_path / "out" / "good" / "curvature.csv").exists()
    assert "scene bad.toml" in capsys.readouterr().err


def test_loads_takes_text_and_refuses_what_is_not_text():
    scene = loads((SHIPPED / "fig2b.toml").read_text(), "mine.toml")
    assert scene.name == "mine"
    with pytest.raises(SceneError, match="expected the text"):
        loads(b"[rod]")


# 5. the output folder is one run

def test_out_is_checked_before_any_work(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["scene", str(SHIPPED / "fig2b.toml"), "--out", str(blocker)]) == 3
    assert "--out" in capsys.readouterr().err and blocker.read_text() == "x"
    assert main(["scene", str(SHIPPED / "fig2b.toml"), "--out", str(blocker / "below")]) == 3


def test_an_unwritable_out_is_named_before_any_work(tmp_path, capsys, monkeypatch):
    locked = tmp_path / "locked"
    locked.mkdir()
    monkeypatch.setattr(os, "access", lambda path, mode: False)  # as for a user without write permission
    assert main(["scene", str(SHIPPED / "fig2b.toml"), "--out", str(locked)]) == 3
    assert "is not writable" in capsys.readouterr().err and list(locked.iterdir()) == []


def test_a_rerun_replaces_the_folder_as_a_whole(tmp_path):
    wide = variant(tmp_path, "fig2b", "same", {("output", "want"): ["curvature", "torsion", "centerline"]})
    assert main(["scene", str(wide), "--out", str(tmp_path / "out")]) == 0
    narrow = variant(tmp_path, "fig2b", "same", {("output", "want"): ["curvature"]})
    assert main(["scene", str(narrow), "--out", str(tmp_path / "out")]) == 0
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["same"]
    assert sorted(p.name for p in (tmp_path / "out" / "same").iterdir()) == ["curvature.csv", "summary.json"]


def test_two_scenes_with_one_stem_in_one_call_are_refused(tmp_path, capsys):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first = variant(tmp_path / "a", "fig2b", "twin", {("output", "want"): ["curvature"]})
    second = variant(tmp_path / "b", "fig2b", "twin", {("output", "want"): ["torsion"]})
    assert main(["scene", str(first), str(second), "--out", str(tmp_path / "out")]) == 3
    assert "stem 'twin'" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()  # refused before any work, the first scene's too


def _run_in_background(scene, out):
    return subprocess.Popen([sys.executable, "-m", "rods", "scene", str(scene), "--out", str(out)], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def test_concurrent_runs_on_one_folder_leave_one_whole_run(tmp_path):
    wants = (["curvature", "torsion"], ["centerline"])
    scenes = []
    for number, want in enumerate(wants):
        (tmp_path / str(number)).mkdir()
        scenes.append(variant(tmp_path / str(number), "fig2c", "shared", {("output", "want"): want}))
    processes = [_run_in_background(scene, tmp_path / "out") for scene in scenes * 2]
    for process in processes:
        assert process.wait(timeout=120) == 0, process.stderr.read().decode()
    folder = sorted(p.name for p in (tmp_path / "out" / "shared").iterdir())
    assert folder in (["curvature.csv", "summary.json", "torsion.csv"], ["centerline.csv", "summary.json"])
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["shared"]


PAUSED_RUN = """
import sys
from simulate.output.files import write_folder

class Paused(dict):
    def items(self):  # one file staged, then the run waits (for ever) until it is terminated
        yield "curvature.csv", "s,k\\n0,1\\n"
        print("staged", flush=True)
        sys.stdin.read()
        yield "summary.json", "{}"

write_folder(sys.argv[1], Paused())
"""


def test_a_terminated_run_leaves_no_temporary_files_and_a_dead_runs_staging_is_cleared(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    dead = out / ".slow.partial-999999999-x"
    dead.mkdir()
    (dead / "curvature.csv").write_text("half")
    # the run stops at a known point (a file staged, the folder not swapped): no race with the clock
    process = subprocess.Popen([sys.executable, "-c", PAUSED_RUN, str(out / "slow")], cwd=ROOT, stdin=subprocess.PIPE,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    staged = lambda: [p for p in out.iterdir() if p.name.startswith(f".slow.partial-{process.pid}-")]
    assert process.stdout.readline() == "staged\n", process.stderr.read()
    assert len(staged()) == 1 and (staged()[0] / "curvature.csv").is_file()
    process.terminate()
    assert process.wait(timeout=60) == 128 + signal.SIGTERM  # stopped while writing, through SystemExit
    process.stdin.close()
    assert not staged() and not (out / "slow").exists() and dead.exists()  # a live run never touches others' staging
    quick = variant(tmp_path, "fig2c", "slow", {("output", "want"): ["curvature"]})
    assert main(["scene", str(quick), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["slow"]


# 7. what a user reads

def test_version_and_a_misspelt_label_get_answers(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0 and capsys.readouterr().out.startswith("rods ")
    assert main(["derive", "--explain", "dif1"]) == 2
    assert "did you mean dif_1" in capsys.readouterr().err


def test_a_missed_tolerance_is_not_reported_ok(tmp_path, capsys):
    path = variant(tmp_path, "fig2c", "tight", {("output", "tolerance"): 1e-16, ("output", "want"): ["centerline"]})
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert line.split()[0] == "WARN" and "e-" in line


def test_plan_refuses_what_the_run_refuses(tmp_path, capsys):
    path = variant(tmp_path, "fig2c", "planned", {("rod", "bending"): "1 - 1.5*exp(-((s - 50.0005)/1e-4)**2)"})
    assert main(["scene", str(path), "--plan", "--out", str(tmp_path / "out")]) == 3
    assert "B is not positive" in capsys.readouterr().err


def test_a_figure_without_matplotlib_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.delitem(sys.modules, "simulate.output.figures", raising=False)
    with pytest.raises(SceneError, match=r"figures\]"):
        compute(load(SHIPPED / "fig2b.toml"), want=["figure"])


def test_the_helix_axis_is_where_the_placed_helix_is(tmp_path):
    path = variant(tmp_path, "fig2a", "placed", {("solution", "initial_position"): [10.0, -4.0, 2.0],
                                                 ("solution", "initial_frame"): {"tangent": [1, 0, 0], "normal": [0, 0, 1]}})
    result = compute(load(path), want=["centerline"])
    point, direction = (numpy.array(v) for v in (result.summary["helix_axis"]["point"], result.summary["helix_axis"]["direction"]))
    offsets = result["centerline"] - point
    distance = numpy.linalg.norm(offsets - numpy.outer(offsets @ direction, direction), axis=1)
    assert numpy.ptp(distance) < 1e-9 and abs(distance[0] - result.summary["initial_radius"]) < 1e-9
    planar = compute(load(SHIPPED / "fig1.toml"), want=["centerline"])
    assert "helix_axis" not in planar.summary


def test_console_residuals_carry_their_exponent():
    from checks.report import verdict_table

    row = {"name": "x", "status": "verified", "method": "m", "max_residual": 6.162975822039155e-33, "detail": ""}
    assert "6.16e-33" in verdict_table([row])


def test_summary_json_is_strict_and_non_finite_values_become_null_with_a_warning():
    from simulate.compute import Result
    from simulate.output.files import json_text
    from simulate.run import files_of

    with pytest.raises(ValueError):
        json_text({"x": float("nan")})
    result = Result(numpy.zeros(2), {}, {"warnings": [], "computed": {"centerline": {"error_estimate": float("inf")}}})
    files, summary = files_of(result)
    assert strict_json(files["summary.json"])["computed"]["centerline"]["error_estimate"] is None
    assert "computed.centerline.error_estimate" in summary["warnings"][-1]


def test_a_closed_form_centerline_warns_when_its_rounding_exceeds_the_tolerance(tmp_path):
    path = variant(tmp_path, "fig2a", "exact", {("output", "tolerance"): 1e-17, ("output", "want"): ["centerline"]})
    result = compute(load(path))
    assert result.summary["computed"]["centerline"]["method"].startswith("closed form")
    assert len(result.summary["warnings"]) == 1 and "tolerance 1e-17 not met" in result.summary["warnings"][0]


@pytest.mark.parametrize("bending, verdict", [("1 + exp(1)*s", True), ("1 - exp(1)*s/10", True), ("1 - exp(1)*s", False)])
def test_constants_such_as_e_are_enclosed_like_numbers(bending, verdict):
    from simulate.scene.expressions import Profile, parse

    profile = Profile(parse(bending, {}, "test"), bending, "test")
    if verdict:
        profile.check_positive(3)
    else:
        with pytest.raises(SceneError, match=r"first at s = 0\.36787944"):
            profile.check_positive(3)


@pytest.mark.parametrize("rod, solution, named", [
    ('length = 6.283185307179586e-200\nbending = "1e300"', "curvature = 1e200", r"\[solution\] curvature = 1e\+200: .*c0 = B K\^2 .* overflows"),
    ('length = 6.283185307179586e300\nbending = "1e-300"', "curvature = 1e-300", r"\[solution\] curvature = 1e-300: .*underflows to 0"),
    # c0 = 1 given with K = 1e-300: B = c0 / K^2 = 1e600 ("[solution] (ring stiffness): a constant overflows")
    ('length = 6.283185307179586\ntwisting = "1.4"', "curvature = 1e-300\nc0 = 1",
     r"\[solution\] curvature = 1e-300: the ring's stiffness c0 / K\^2 = 1 / \(1e-300\)\^2 overflows in float64"),
    ('length = 6.283185307179586\nbending = "1"\ntwisting = "1e-320"', "curvature = 1",
     r"\[rod\] twisting = '1e-320'; \[rod\] bending = '1': stability: C / B up to 1e-320"),
    # a minicircle in SI numbers without [units] (B in J m) with C left at 86 (kT nm): NaN in the count
    ('length = 4.2840000000000005e-08\nbending = "2.0582e-28"\ntwisting = "86"', "curvature = 146666323.69700247",
     r"\[rod\] twisting = '86'; \[rod\] bending = '2.0582e-28': stability: C / B up to 4.18e\+29: .* float64 cannot decide"),
    ('length = 6.283185307179586\nbending = "2.0582e-28"\ntwisting = "86"', "curvature = 1.0",
     r"\[rod\] twisting = '86'; \[rod\] bending = '2.0582e-28': stability: C / B up to 4.18e\+29"),
    # c0 = 1e-300 with C = 1.4: a raw LAPACK "DLASCL parameter number 4" after 32 s
    ('length = 6.283185307179586\ntwisting = "1.4"', "curvature = 1.0\nc0 = 1e-300",
     r"\[rod\] twisting = '1.4'; \[solution\] c0 = 1e-300: stability: C / B up to 1.4e\+300"),
    ('length = 6.283185307179586\nbending = "0"\ntwisting = "1.4"', "curvature = 1.0",
     r"\[rod\] bending: '0' is not positive"),
])
def test_a_ring_at_the_edge_of_float64_is_refused_naming_what_fails(tmp_path, capsys, rod, solution, named):
    path = tmp_path / "edge.toml"
    path.write_text(f"[rod]\n{rod}\ntorsional_moment = 0\n[solution]\nfamily = \"ring\"\n{solution}\n"
                    "[output]\nwant = [\"stability\"]\nsamples = 51\n")
    started = time.perf_counter()
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) == 3
    assert time.perf_counter() - started < 15  # refused before the solve (the LAPACK failure came after 32 s)
    err = capsys.readouterr().err
    assert re.search(named, err) and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "out" / "edge").exists()


def test_a_ring_torque_beyond_float64_is_refused_naming_the_torque(tmp_path, capsys):
    """michell.toml with M3 = 1e300: the refusal named C = 1.4 and c0 = 1 (and asked about B and C's units),
    never [rod] torsional_moment, the field out of range."""
    text = (pathlib.Path(__file__).parents[2] / "scenes" / "michell.toml").read_text()
    path = tmp_path / "edge.toml"
    path.write_text(text.replace("torsional_moment = 1.5", "torsional_moment = 1e300")
                    .replace('want = ["stability", "figure"]', 'want = ["stability"]'))
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) == 3
    err = capsys.readouterr().err
    assert re.search(r"edge: \[rod\] torsional_moment = 1e\+300: stability: \|M3\| L / \(2 pi <B>\) = 1e\+300", err), err
    assert "twisting" not in err and "same units" not in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize("bending", ['"1"', '"1.0"', '"1e0"', '"2/2"', "1"])
def test_a_constant_ring_bending_with_a0_b0_c0_is_refused_whatever_its_spelling(bending):
    """bending = "1" with a0 = 0.3, c0 = 2 ran B = 2 + 0.3 cos s as if no bending were given ("1.0" was refused)."""
    text = (f'[rod]\nlength = 6.283185307179586\nbending = {bending}\ntwisting = "1.4"\n[solution]\nfamily = "ring"\n'
            'curvature = 1.0\na0 = 0.3\nc0 = 2\n[output]\nwant = ["stability"]\n')
    with pytest.raises(SceneError, match=r"\[rod\] bending: .* and \[solution\] a0, c0 both give the ring's B"):
        loads(text, "twice.toml")
    alone = loads(text.replace(f"bending = {bending}\n", ""), "once.toml")  # without bending: (ring) as given
    assert alone.settings["a0"] == 0.3 and alone.settings["c0"] == 2.0
    homogeneous = loads(text.replace("a0 = 0.3\nc0 = 2\n", ""), "homogeneous.toml")  # alone: c0 = B K^2 = 1
    assert homogeneous.settings["c0"] == 1.0 and "a0" not in homogeneous.settings


@pytest.mark.parametrize("given, hint", [('"42.84nm"', r"takes a space before the unit"), ('"1e3"', r"without quotes"),
                                         ('"long"', r"got 'long'$")])
def test_a_string_given_for_a_number_says_what_it_most_likely_meant(tmp_path, capsys, given, hint):
    path = tmp_path / "typo.toml"
    path.write_text(f'[rod]\nlength = {given}\nbending = "1"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
                    '[output]\nwant = ["curvature"]\n')
    assert main(["scene", str(path), "--out", str(tmp_path / "out")]) == 3
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert "[rod] length: expected a number" in message and re.search(hint, message), message


def _frame_scene(tangent, normal):
    return loads('[rod]\nlength = 1\nbending = "1"\n[solution]\nfamily = "planar"\ninitial_curvature = 1\n'
                 f'initial_frame = {{tangent = {tangent}, normal = {normal}}}\n[output]\nwant = ["centerline"]\n'
                 'samples = 11\n', "frame.toml")


@pytest.mark.parametrize("tangent, normal, plain_tangent, plain_normal", [
    ("[0, 1e308, 1e308]", "[1, 0, 0]", "[0, 1, 1]", "[1, 0, 0]"),
    ("[0, 1e-320, 0]", "[1e-320, 0, 0]", "[0, 1, 0]", "[1, 0, 0]")])
def test_an_initial_frame_at_float64s_edges_is_a_direction_like_any_other(tangent, normal, plain_tangent, plain_normal):
    """(0, 1e308, 1e308) and (0, 1e-320, 0) were refused as not "nonzero finite" (their norm overflowed or
    underflowed): scaled by the largest component first, they give the centerline of (0, 1, 1) and (0, 1, 0)."""
    edge = compute(_frame_scene(tangent, normal)).tables["centerline"][1]
    plain = compute(_frame_scene(plain_tangent, plain_normal)).tables["centerline"][1]
    assert numpy.all(numpy.isfinite(edge)) and numpy.max(numpy.abs(edge - plain)) <= 1e-15 * numpy.max(numpy.abs(plain))


def test_a_zero_initial_tangent_is_refused_saying_so():
    with pytest.raises(SceneError, match=r"initial_frame\.tangent: is zero: it must give a direction"):
        _frame_scene("[0, 0, 0]", "[1, 0, 0]")
