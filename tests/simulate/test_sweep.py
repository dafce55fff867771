"""rods sweep: the grid, failures as rows, resuming, local processes against a Dask LocalCluster."""
import csv
import json
from pathlib import Path

import pytest

from rods.cli import main
from simulate import sweep
from simulate.scene.errors import SceneError

SCENES = Path(__file__).resolve().parents[2] / "scenes"
STUDY = """
[rod]
length = 12
bending = "1 + amp*sin(s)"
twisting = "0.7"
torsional_moment = 1.0

[parameters]
amp = 0.1

[solution]
family = "straight"

[output]
want = ["stability"]
samples = 11
"""


def _study(tmp_path, text=STUDY, name="twisted"):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def _comparable(table):
    """Rows without their timings, which differ from run to run."""
    return [{k: v for k, v in row.items() if k not in sweep.TIMINGS} for row in table]


def test_vary_reads_ranges_and_lists_and_names_what_is_wrong():
    assert sweep.parse_vary("eps=0:0.5:3").values == (0.0, 0.25, 0.5)
    assert sweep.parse_vary("rod.length = 1,2.5").values == (1.0, 2.5)
    assert sweep.parse_vary("x=2:2:1").values == (2.0,)
    assert sweep.parse_vary("x=0.1:0.4:13").values[-1] == 0.4  # STOP itself, not 0.1 + 0.3 rounded
    for bad, message in (("eps", "NAME=START"), ("eps=0:1", "START:STOP:COUNT"), ("eps=0:1:2.5", "whole number"),
                         ("x=1:2:1", r"^--vary x=1:2:1: COUNT = 1 gives START \(1\) alone and drops STOP \(2\)"),
                         ("eps=0:1:0", "whole number"), ("eps=a,b", "expected a number"),
                         ("eps=inf:1:2", "finite number"), ("eps=0,nan", "finite number")):
        with pytest.raises(SceneError, match=message):
            sweep.parse_vary(bad)


def test_the_grid_sets_parameters_and_dotted_keys_last_axis_fastest(tmp_path):
    the_study = sweep.study(_study(tmp_path), ["amp=0,0.2", "rod.torsional_moment=0.5:1.5:3"])
    points = sweep.grid(the_study.document, the_study.axes, "x")
    assert [values for values, _ in points] == [(0.0, 0.5), (0.0, 1.0), (0.0, 1.5), (0.2, 0.5), (0.2, 1.0), (0.2, 1.5)]
    assert points[4][1]["parameters"]["amp"] == 0.2 and points[4][1]["rod"]["torsional_moment"] == 1.0
    assert len({sweep.key_of(document) for _, document in points}) == 6
    with pytest.raises(SceneError, match=r"no such number in the scene \(did you mean 'rod.length'\?\); its numbers: amp, output.samples, rod.length"):
        sweep.grid(the_study.document, [sweep.Axis("rod.lenght", (1.0,))], "x")
    with pytest.raises(SceneError, match="not a number"):
        sweep.grid(the_study.document, [sweep.Axis("rod.bending", (1.0,))], "x")
    for twice in (["amp=0,1", "amp=2,3"], ["amp=0,1", "parameters.amp=2,3"]):  # one field, by one or two names
        with pytest.raises(SceneError, match=r"amp.* vary one field \(parameters\.amp\) twice: vary it once"):
            sweep.grid(the_study.document, [sweep.parse_vary(text) for text in twice], "x")


def test_failing_points_are_rows_and_the_exit_status_counts_them(tmp_path, capsys):
    path = _study(tmp_path)
    status = main(["sweep", str(path), "--vary", "amp=0.5,1.5,2", "--vary", "rod.length=4,12", "--workers", "2",
                   "--out", str(tmp_path / "out")])
    rows = list(csv.DictReader((tmp_path / "out" / "twisted" / "sweep.csv").open()))
    assert len(rows) == 6 and status == 4  # amp >= 1 makes B reach zero: four refused points
    refused = [r for r in rows if r["status"] == "refused"]
    assert len(refused) == 4 and all("[rod] bending" in r["message"] for r in refused)
    ok = [r for r in rows if r["status"] == "ok"]
    assert {r["clamped_stable"] for r in ok} == {"True", "False"}  # L = 4 is below the critical length, 12 above
    assert "4 failed" in capsys.readouterr().out


def test_an_interrupted_sweep_resumes_and_matches_an_uninterrupted_one(tmp_path):
    the_study = sweep.study(_study(tmp_path), ["amp=0:0.4:5"])
    whole, _ = sweep.run_sweep(the_study, tmp_path / "whole", workers=1)

    def interrupt(done, total):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(the_study, tmp_path / "cut", workers=1, progress=interrupt)
    assert len(list((tmp_path / "cut" / "twisted" / "points").glob("*.json"))) == 3
    assert not (tmp_path / "cut" / "twisted" / "sweep.csv").exists()  # nothing half-assembled
    resumed, count = sweep.run_sweep(the_study, tmp_path / "cut", workers=1)
    assert count == 3 and _comparable(resumed) == _comparable(whole)
    again, count = sweep.run_sweep(the_study, tmp_path / "cut", workers=2)
    assert count == 5 and again == resumed  # nothing recomputed: the very rows, timings included


def test_a_dask_local_cluster_gives_the_local_rows(tmp_path):
    distributed = pytest.importorskip("distributed")
    the_study = sweep.study(_study(tmp_path), ["amp=0:0.3:4", "rod.length=6,12"])
    local, _ = sweep.run_sweep(the_study, tmp_path / "local", workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        remote, _ = sweep.run_sweep(the_study, tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert _comparable(remote) == _comparable(local)
    written = lambda folder: [{k: v for k, v in r.items() if k != "seconds"}
                              for r in csv.DictReader((folder / "twisted" / "sweep.csv").open())]
    assert written(tmp_path / "dask") == written(tmp_path / "local")


def test_a_figure_is_drawn_over_one_or_two_names(tmp_path):
    path = _study(tmp_path, STUDY.replace('want = ["stability"]', 'want = ["stability", "figure"]'), "drawn")
    sweep.run_sweep(sweep.study(path, ["rod.length=5:15:3"]), tmp_path / "one", workers=1)
    sweep.run_sweep(sweep.study(path, ["rod.length=5:15:3", "amp=0,0.2"]), tmp_path / "two", workers=1)
    for folder in ("one", "two"):
        assert (tmp_path / folder / "drawn" / "sweep.png").read_bytes().startswith(b"\x89PNG")
    record = json.loads((tmp_path / "two" / "drawn" / "sweep.json").read_text())
    assert record["points"] == 6 and record["failed"] == 0 and set(record["axes"]) == {"rod.length", "amp"}


def test_a_scene_file_carries_its_own_sweep_table_and_runs_as_a_scene(tmp_path):
    path = _study(tmp_path, STUDY + '\n[sweep]\namp = [0, 0.3]\n"rod.length" = "8:10:2"\n', "carried")
    the_study = sweep.study(path)
    assert [a.name for a in the_study.axes] == ["amp", "rod.length"]
    assert main(["scene", str(path), "--out", str(tmp_path / "scene")]) == 0  # the base point; [sweep] is not a scene key
    with pytest.raises(SceneError, match="expected a list of numbers"):
        sweep.study(_study(tmp_path, STUDY + '\n[sweep]\namp = "fast"\n', "bad"))
    with pytest.raises(SceneError, match=r"\[sweep\] amp: .*'0:1:1' \(COUNT = 1 gives START \(0\) alone and drops STOP"):
        sweep.study(_study(tmp_path, STUDY + '\n[sweep]\namp = "0:1:1"\n', "stepped"))


def test_nothing_to_vary_is_refused(tmp_path, capsys):
    assert main(["sweep", str(_study(tmp_path)), "--out", str(tmp_path)]) == 101
    assert "nothing to vary" in capsys.readouterr().err


def test_the_shipped_study_varies_the_amplitude_and_the_initial_curvature():
    the_study = sweep.study(SCENES / "critical_length_sweep.toml")
    names = {a.name: a.values for a in the_study.axes}
    assert names["eps"][0] == 0 and names["eps"][-1] == 0.5
    assert names["solution.initial_curvature"][0] == 0.1 and names["solution.initial_curvature"][-1] == 0.4
    assert "stability" in the_study.want


def test_keep_points_writes_each_points_folder_under_its_hash(tmp_path):
    the_study = sweep.study(_study(tmp_path), ["amp=0,0.2"])
    table, _ = sweep.run_sweep(the_study, tmp_path / "kept", workers=1, keep_points=True)
    for row in table:
        assert (tmp_path / "kept" / "twisted" / "point-tables" / row["point"] / "summary.json").is_file()
    plain, _ = sweep.run_sweep(the_study, tmp_path / "plain", workers=1)
    assert not (tmp_path / "plain" / "twisted" / "point-tables").exists()


def test_keep_points_on_a_resumed_sweep_runs_the_points_that_have_no_tables(tmp_path, capsys):
    command = ["sweep", str(_study(tmp_path)), "--vary", "amp=0,0.2,1.5", "--workers", "1", "--out", str(tmp_path / "o")]
    assert main(command) == 1  # amp = 1.5 makes B reach zero: refused, a point without tables
    first = list(csv.DictReader((tmp_path / "o" / "twisted" / "sweep.csv").open()))
    capsys.readouterr()
    assert main(command + ["--keep-points"]) == 1
    tables = tmp_path / "o" / "twisted" / "point-tables"
    out = capsys.readouterr().out
    assert f"--keep-points: 2 stored points have no tables under {tables}; they are run again to write them" in out
    assert "3 points (1 from an earlier run)" in out  # the refused row is resumed: it has no tables to write
    assert sorted(p.name for p in tables.iterdir()) == sorted(r["point"] for r in first if r["status"] == "ok")
    again = list(csv.DictReader((tmp_path / "o" / "twisted" / "sweep.csv").open()))
    assert [{k: v for k, v in r.items() if k != "seconds"} for r in again] == \
        [{k: v for k, v in r.items() if k != "seconds"} for r in first]
    assert main(command + ["--keep-points"]) == 1
    out = capsys.readouterr().out
    assert "--keep-points" not in out and "3 points (3 from an earlier run)" in out


# --- resuming after every kind of change and damage (issue 26) ------------------------------------

CHANGES = {  # a change of the scene file that is not one of the varied names: every stored row is stale
    "output want": ('want = ["stability"]', 'want = ["stability", "residual"]'),
    "output samples": ("samples = 11", "samples = 12"),
    "output tolerance": ("samples = 11", "samples = 11\ntolerance = 1e-9"),
    "rod length": ("length = 12", "length = 13"),
    "rod twisting": ('twisting = "0.7"', 'twisting = "0.75"'),
    "rod bending": ('bending = "1 + amp*sin(s)"', 'bending = "1 + amp*cos(s)"'),
    "parameters": ("amp = 0.1", "amp = 0.1\nunused = 2"),
    "solution": ('family = "straight"', 'family = "straight"\nexpect = "not-an-equilibrium"'),
}


@pytest.mark.parametrize("change", list(CHANGES))
def test_a_sweep_resumed_after_a_change_of_its_scene_reruns_every_point(tmp_path, change):
    old, new = CHANGES[change]
    assert STUDY.count(old) == 1
    sweep.run_sweep(sweep.study(_study(tmp_path), ["rod.torsional_moment=0.5,1"]), tmp_path / "out", workers=1)
    changed = sweep.study(_study(tmp_path, STUDY.replace(old, new)), ["rod.torsional_moment=0.5,1"])
    resumed, count = sweep.run_sweep(changed, tmp_path / "out", workers=1)
    fresh, _ = sweep.run_sweep(changed, tmp_path / "fresh", workers=1)
    assert count == 0 and _comparable(resumed) == _comparable(fresh)
    if change == "output want":
        assert all("residual_max" in row for row in resumed)


def test_a_sweep_resumed_with_more_values_runs_only_the_new_points(tmp_path):
    path = _study(tmp_path)
    sweep.run_sweep(sweep.study(path, ["amp=0,0.2"]), tmp_path / "out", workers=1)
    grown = sweep.study(path, ["amp=0,0.1,0.2"])
    table, count = sweep.run_sweep(grown, tmp_path / "out", workers=1)
    assert count == 2 and _comparable(table) == _comparable(sweep.run_sweep(grown, tmp_path / "fresh", workers=1)[0])


DAMAGE = {
    "truncated": lambda text: text[: len(text) // 2],
    "empty": lambda text: "",
    "not utf-8": lambda text: "\udcff",
    "a list": lambda text: "[1, 2]",
    "no status": lambda text: json.dumps({k: v for k, v in json.loads(text).items() if k != "status"}),
    "an unknown status": lambda text: json.dumps({**json.loads(text), "status": "fine"}),
    "warnings not a count": lambda text: json.dumps({**json.loads(text), "warnings": "none"}),
    "no verdict": lambda text: json.dumps({k: v for k, v in json.loads(text).items() if k != "verdict"}),
    "message null": lambda text: json.dumps({**json.loads(text), "message": None}),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_a_damaged_stored_row_is_run_again(tmp_path, damage):
    the_study = sweep.study(_study(tmp_path), ["amp=0,0.2,0.4"])
    whole, _ = sweep.run_sweep(the_study, tmp_path / "out", workers=1)
    stored = tmp_path / "out" / "twisted" / "points" / f"{whole[1]['point']}.json"
    stored.write_bytes(DAMAGE[damage](stored.read_text()).encode("utf-8", "surrogateescape"))
    again, count = sweep.run_sweep(the_study, tmp_path / "out", workers=1)
    assert count == 2 and _comparable(again) == _comparable(whole)
    assert sweep.stored_row(stored) is not None  # rewritten whole


def test_a_row_with_a_warning_counts_as_failed(tmp_path, capsys):
    text = STUDY.replace('family = "straight"', 'family = "generalized-helix"\ninitial_curvature = 0.3')
    path = _study(tmp_path, text.replace('want = ["stability"]', 'want = ["centerline"]\ntolerance = 1e-10'), "warned")
    status = main(["sweep", str(path), "--vary", "output.tolerance=1e-10,1e-17", "--workers", "1", "--out", str(tmp_path / "o")])
    rows = list(csv.DictReader((tmp_path / "o" / "warned" / "sweep.csv").open()))
    assert [r["status"] for r in rows] == ["ok", "warning"] and rows[1]["warnings"] == "1"
    assert "tolerance 1e-17 not met" in rows[1]["message"]
    assert status == 1 and "1 failed" in capsys.readouterr().out
    assert json.loads((tmp_path / "o" / "warned" / "sweep.json").read_text())["failed"] == 1


# --- stopping cleanly -------------------------------------------------------------------------------

def test_out_is_checked_before_any_work(tmp_path, capsys, monkeypatch):
    (tmp_path / "file").write_text("")
    monkeypatch.setattr(sweep, "grid", lambda *a: pytest.fail("work began"))
    assert main(["sweep", str(_study(tmp_path)), "--vary", "amp=0,0.1", "--out", str(tmp_path / "file")]) == 101
    assert capsys.readouterr().err.strip() == f"rods sweep: --out {tmp_path / 'file'}: exists and is not a folder"


@pytest.mark.parametrize("address, problem", [("tcp://127.0.0.1:9", "no scheduler answered within 5 s"),
                                              ("bogus::address", "is not a scheduler address")])
def test_a_dead_or_malformed_scheduler_is_one_line_and_exit_101(tmp_path, capsys, address, problem):
    pytest.importorskip("distributed")
    status = main(["sweep", str(_study(tmp_path)), "--vary", "amp=0,0.1", "--scheduler", address, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert status == 101 and len(err.splitlines()) == 1 and err.startswith(f"error: rods sweep --scheduler {address}: {problem}")


def test_ctrl_c_ends_the_workers_keeps_every_stored_point_and_resumes(tmp_path, capsys, monkeypatch):
    import multiprocessing

    the_study = sweep.study(_study(tmp_path), ["amp=0:0.4:9"])
    whole, _ = sweep.run_sweep(the_study, tmp_path / "whole", workers=1)
    store, stored = sweep._store, []

    def store_then_interrupt(folder, key, row):
        stored.append(store(folder, key, row))
        if len(stored) == 3:
            raise KeyboardInterrupt
        return row

    monkeypatch.setattr(sweep, "_store", store_then_interrupt)
    status = main(["sweep", str(tmp_path / "twisted.toml"), "--vary", "amp=0:0.4:9", "--workers", "2", "--out", str(tmp_path / "cut")])
    err = capsys.readouterr().err.strip()
    assert status == 130 and err == (f"rods sweep: stopped by Ctrl-C: 3 of 9 points are stored under {tmp_path / 'cut' / 'twisted' / 'points'}; "
                                     "the same command resumes from them")
    assert multiprocessing.active_children() == []  # the pool's workers are ended, not left computing the queue
    assert len(list((tmp_path / "cut" / "twisted" / "points").glob("*.json"))) == 3
    monkeypatch.setattr(sweep, "_store", store)
    resumed, count = sweep.run_sweep(the_study, tmp_path / "cut", workers=2)
    assert count == 3 and _comparable(resumed) == _comparable(whole)


def test_keep_points_and_the_scene_folder_are_resolved_on_the_client(tmp_path, monkeypatch):
    (tmp_path / "work").mkdir()
    monkeypatch.chdir(tmp_path / "work")
    the_study = sweep.study(Path("..") / _study(tmp_path).name, ["amp=0,0.2"])
    seen = []
    monkeypatch.setattr(sweep, "run_point", lambda document, name, keep, allowed: seen.append((name, keep)) or
                        {"status": "ok", "message": "", "verdict": "equilibrium", "warnings": 0, "seconds": 0.0})
    sweep.run_sweep(the_study, "relative", workers=1, keep_points=True)
    assert seen == [(str(tmp_path / "twisted.toml"), str(tmp_path / "work" / "relative" / "twisted" / "point-tables"))] * 2
