"""The command line: exit codes, JSON shape, explanations, errors."""
import json
import time

import pytest

from rods.cli import main
from tests.paper import paper_labels
from tests.simulate.scenes import SHIPPED

SHIPPED_DNA = SHIPPED / "dna-126bp.toml"


def test_check_equations_writes_every_label_with_status_and_method(tmp_path, capsys):
    target = tmp_path / "report.json"
    assert main(["check", "--equations", "--json", str(target)]) == 0
    report = json.loads(target.read_text())
    rows = report["equations"]
    assert {row["label"] for row in rows} == set(paper_labels())
    for row in rows:
        assert set(row) == {"label", "status", "method", "printed", "derived", "detail"}
    dif3r = next(row for row in rows if row["label"] == "dif3r")
    assert dif3r["status"] == "misprint" and "srepr" in dif3r["printed"] and "latex" in dif3r["derived"]


def test_explain_prints_the_chain_with_results(capsys):
    assert main(["derive", "--explain", "eq_B2"]) == 0
    out = capsys.readouterr().out
    assert "(eq_B1)" in out and "(lan2)" in out and "(kir1_a)" in out and "\\tau_{F}" in out


def test_explain_an_unknown_label_names_it(capsys):
    assert main(["derive", "--explain", "dif_9"]) == 2
    assert "no step labelled 'dif_9'" in capsys.readouterr().err


def test_explain_answers_an_unknown_label_with_the_nearest_ones_without_deriving(capsys, monkeypatch):
    from derive import registry

    def derived():
        raise AssertionError("the derivation ran for a label that does not exist")

    monkeypatch.setattr(registry, "derivation", derived)  # the derivation costs about 20 s
    started = time.perf_counter()
    assert main(["derive", "--explain", "closd_michel"]) == 2
    assert time.perf_counter() - started < 10
    err = capsys.readouterr().err
    assert "no step labelled 'closd_michel'; did you mean closed_michell" in err and "jac_clamped" not in err
    assert main(["derive", "--explain", "zzzz"]) == 2  # nothing near: every label, so the user can pick
    assert "jac_clamped" in capsys.readouterr().err



def test_bench_is_a_subcommand_with_its_options(capsys):
    import pytest

    with pytest.raises(SystemExit) as stop:
        main(["bench", "--help"])
    out = capsys.readouterr().out
    assert stop.value.code == 0 and "--quick" in out and "--out" in out and "--strict" in out


def test_a_missing_paper_skips_outside_ci_and_fails_in_ci(tmp_path, monkeypatch):
    import pytest

    from tests.paper import paper_labels

    missing = tmp_path / "nowhere.txt"
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception, match="paper source not found"):
        paper_labels(missing)
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="CI needs the shared folder"):
        paper_labels(missing)


def test_a_baseline_records_every_verdict_and_any_change_fails(tmp_path, capsys):
    recorded = tmp_path / "baseline.json"
    assert main(["check", "--equations", "--quiet", "--write-baseline", str(recorded)]) == 0
    assert main(["check", "--equations", "--quiet", "--baseline", str(recorded)]) == 0
    baseline = json.loads(recorded.read_text())
    assert baseline["equations"]["dif3r"]["status"] == "misprint" and baseline["equations"]["dif_1"]["status"] == "match"
    baseline["equations"]["dif3r"]["status"] = "match"  # as if the misprint had been transcribed away
    recorded.write_text(json.dumps(baseline))
    capsys.readouterr()
    assert main(["check", "--equations", "--quiet", "--baseline", str(recorded)]) == 1
    assert "equations dif3r: match -> misprint" in capsys.readouterr().out


def test_ctrl_c_of_a_scene_is_one_line_and_leaves_nothing_half_written(tmp_path, capsys, monkeypatch):
    from simulate.output import files
    from tests.simulate.scenes import SHIPPED

    locked = files._locked
    calls = []

    def interrupted(folder):
        calls.append(folder)
        if len(calls) == 2:  # the second scene, staged and about to be swapped in
            raise KeyboardInterrupt
        return locked(folder)

    monkeypatch.setattr(files, "_locked", interrupted)
    out = tmp_path / "out"
    status = main(["scene", str(SHIPPED / "fig2b.toml"), str(SHIPPED / "fig1.toml"), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert status == 130 and err == (f"rods scene: stopped by Ctrl-C at {SHIPPED / 'fig1.toml'}: nothing of it was written "
                                     f"under {out} (the folders of the scenes before it are whole)")
    assert sorted(p.name for p in out.iterdir()) == ["fig2b"]  # no staging folder, no fig1
    assert (out / "fig2b" / "summary.json").is_file()


def _regular_file(tmp_path):
    blocker = tmp_path / "FILE"
    blocker.write_text("x")
    return blocker


# every command that writes, with a path it cannot write: (id, arguments, the option named, the path named)
UNWRITABLE = [
    ("check-json-under-a-file", ["check", "--equations", "--json", "{file}/x.json"], "--json", "{file}/x.json"),
    ("check-json-all-sections", ["check", "--json", "{file}/x.json"], "--json", "{file}/x.json"),
    ("check-baseline-under-a-file", ["check", "--equations", "--write-baseline", "{file}/base.json"], "--write-baseline",
     "{file}/base.json"),
    ("check-json-a-folder", ["check", "--equations", "--json", "{tmp}"], "--json", "{tmp}"),
    ("reproduce-out-a-file", ["reproduce", "--out", "{file}"], "--out", "{file}"),
    ("bench-out-a-file", ["bench", "--quick", "--out", "{file}"], "--out", "{file}"),
    ("derive-out-a-file", ["derive", "--out", "{file}"], "--out", "{file}"),
    ("scene-out-a-file", ["scene", "{scenes}/fig2b.toml", "--out", "{file}"], "--out", "{file}"),
    ("design-out-under-a-file", ["design", "{scenes}/inverse-nucleosome.toml", "--out", "{file}/below"], "--out",
     "{file}/below"),
    ("sweep-out-a-file", ["sweep", "{scenes}/critical_length_sweep.toml", "--out", "{file}"], "--out", "{file}"),
]


@pytest.mark.parametrize("arguments, option, named", [row[1:] for row in UNWRITABLE], ids=[row[0] for row in UNWRITABLE])
def test_every_command_that_writes_refuses_an_unwritable_output_path_before_any_work(tmp_path, capsys, arguments,
                                                                                   option, named):
    from tests.simulate.scenes import SHIPPED

    blocker = _regular_file(tmp_path)
    fill = {"file": blocker, "tmp": tmp_path, "scenes": SHIPPED}
    started = time.perf_counter()
    status = main([a.format(**fill) for a in arguments])
    seconds = time.perf_counter() - started
    err = capsys.readouterr().err.strip()
    assert status != 0 and seconds < 10, (status, seconds)  # the work takes from 20 s (check) to minutes (bench)
    assert len(err.splitlines()) == 1 and err.startswith(f"rods {arguments[0]}: {option} {named.format(**fill)}: "), err
    assert blocker.read_text() == "x" and sorted(p.name for p in tmp_path.iterdir()) == ["FILE"]


def test_derive_refuses_a_new_out_folder_it_cannot_create_but_not_an_existing_read_only_one(tmp_path, capsys, monkeypatch):
    import os

    from derive import registry

    def derived():
        raise AssertionError("the derivation ran")

    monkeypatch.setattr(registry, "derivation", derived)
    monkeypatch.setattr(os, "access", lambda path, mode: False)  # as for a user without write permission
    started = time.perf_counter()
    assert main(["derive", "--out", str(tmp_path / "new")]) == 2 and time.perf_counter() - started < 10
    assert capsys.readouterr().err.strip() == f"rods derive: --out {tmp_path / 'new'}: {tmp_path} is not writable"
    with pytest.raises(AssertionError, match="the derivation ran"):  # an existing folder passes: it may be up to date
        main(["derive", "--out", str(tmp_path)])


def test_a_scene_folder_that_is_a_file_under_out_is_refused_before_any_scene_runs(tmp_path, capsys):
    (tmp_path / "fig1").write_text("x")  # where fig1's folder would go; fig2b's run first would be work lost
    started = time.perf_counter()
    assert main(["scene", str(SHIPPED / "fig2b.toml"), str(SHIPPED / "fig1.toml"), "--out", str(tmp_path)]) == 3
    assert time.perf_counter() - started < 10
    assert capsys.readouterr().err.strip() == f"rods scene: --out {tmp_path / 'fig1'}: exists and is not a folder"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig1"]
    (tmp_path / "fig1").unlink()
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "fig1").symlink_to(tmp_path / "elsewhere")  # write_folder replaces a folder whole: never a link
    assert main(["scene", str(SHIPPED / "fig2b.toml"), str(SHIPPED / "fig1.toml"), "--out", str(tmp_path)]) == 3
    assert capsys.readouterr().err.strip().startswith(f"rods scene: --out {tmp_path / 'fig1'}: is a symbolic link")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["elsewhere", "fig1"]


NUMBER = r"[-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?"


def _unitless_numbers(text, units):
    """The numbers of `text` not followed by one of `units` (counts such as 'index 0' aside)."""
    import re

    text = re.sub(r"index (at least )?\d+", "", text)
    unit = "|".join(re.escape(u) for u in sorted(units, key=len, reverse=True))
    return [m.group(0) for m in re.finditer(rf"(?<![\w.]){NUMBER}(?![\w.])(?! (?:{unit})\b)", text)]


def test_every_number_printed_for_a_scene_with_units_carries_its_unit(tmp_path, capsys):
    from tests.simulate.scenes import variant

    units = {"length": "nm", "energy": "kT"}
    helix = variant(tmp_path, "fig2b", "helix", {("units", "length"): "nm", ("units", "energy"): "kT",
                                                  ("output", "want"): ["centerline", "stability"]})
    ring = variant(tmp_path, "dna_ring", "ring", {("units", "length"): "nm", ("units", "energy"): "kT",
                                                  ("output", "want"): ["centerline", "stability"]})
    plain = variant(tmp_path, "fig2b", "plain", {("output", "want"): ["centerline", "stability"]})
    assert main(["scene", str(helix), str(ring), str(SHIPPED_DNA), str(plain), "--out", str(tmp_path / "out")]) == 0
    lines = [line.split(" -> ")[0] for line in capsys.readouterr().out.splitlines()]
    helix_line, ring_line, dna_line, plain_line = lines
    assert "critical length 30.8923059274 nm (+- " in helix_line and "centerline error <= " in helix_line
    assert "closure gap" in ring_line and "critical M3" in dna_line
    for line in (helix_line, ring_line, dna_line):
        assert _unitless_numbers(line, ["nm", "kT", "turns"]) == [], line
    assert _unitless_numbers(plain_line, ["nm", "kT"]) != []  # the check sees a number without its unit
    assert " nm" not in plain_line  # and a scene without [units] prints none


def test_a_sweep_of_a_scene_with_units_prints_the_swept_values_with_their_unit(tmp_path, capsys):
    status = main(["sweep", str(SHIPPED_DNA), "--vary", "rod.length=-1,-2", "--workers", "1", "--out", str(tmp_path)])
    rows = [line for line in capsys.readouterr().out.splitlines() if "rod.length =" in line]
    assert status == 2 and len(rows) == 2
    assert rows[0].split(":")[0].split() == ["refused", "rod.length", "=", "-1", "nm"]


def test_a_refused_number_of_a_scene_with_units_carries_its_unit(tmp_path, capsys):
    text = SHIPPED_DNA.read_text()
    for name, (old, new), printed in [("short", ('"126 bp"', '"-126 bp"'), "[rod] length: must be positive, got -42.84 nm"),
                                      ("bent", ('"1/126 turn/bp"', '"-1 / nm"'), "[solution] curvature: must be positive, got -1.0 1 / nm")]:
        (tmp_path / f"{name}.toml").write_text(text.replace(old, new))
        assert main(["scene", str(tmp_path / f"{name}.toml"), "--out", str(tmp_path / "out")]) == 3
        assert capsys.readouterr().err.strip() == f"rods scene: scene {name}.toml: {printed}"


def test_the_centerline_warning_of_a_scene_with_units_gives_the_tolerance_and_the_estimate_their_unit(tmp_path, capsys):
    import re

    from tests.simulate.scenes import variant

    tight = variant(tmp_path, "fig2c", "tight", {("units", "length"): "nm", ("units", "energy"): "kT",
                                                 ("output", "want"): ["centerline"], ("output", "tolerance"): "1e-25 nm"})
    assert main(["scene", str(tight), "--out", str(tmp_path / "out")]) == 0
    warning = next(line for line in capsys.readouterr().out.splitlines() if "warning: centerline" in line)
    assert re.search(rf"tolerance 1e-25 nm not met \(error estimate {NUMBER} nm\)", warning), warning


@pytest.mark.parametrize("content", [None, "{not json", "[1, 2]"], ids=["missing", "not-json", "not-a-table"])
def test_check_refuses_an_unreadable_baseline_before_any_check(tmp_path, capsys, monkeypatch, content):
    from checks import equations

    def audited():
        raise AssertionError("the checks ran before the baseline was read")

    monkeypatch.setattr(equations, "audit", audited)
    path = tmp_path / "baseline.json"
    if content is not None:
        path.write_text(content)
    started = time.perf_counter()
    status = main(["check", "--equations", "--quiet", "--baseline", str(path)])
    err = capsys.readouterr().err.strip()
    assert status == 2 and time.perf_counter() - started < 10
    assert len(err.splitlines()) == 1 and err.startswith(f"rods check: --baseline: the baseline {path}"), err


def test_two_scenes_of_one_stem_are_refused_before_any_work(tmp_path, capsys, monkeypatch):
    """`rods scene fig2c.toml fig2c.toml` computed the first scene and only then refused the second."""
    import simulate.run

    ran = []
    monkeypatch.setattr(simulate.run, "run", lambda *a, **k: ran.append(a) or (0, {}))
    shipped = str(SHIPPED / "fig2c.toml")
    assert main(["scene", shipped, shipped, "--out", str(tmp_path / "out")]) == 3
    err = capsys.readouterr().err
    assert "has the stem 'fig2c'" in err and "nothing was run" in err and len(err.strip().splitlines()) == 1, err
    assert ran == [] and not (tmp_path / "out").exists()
