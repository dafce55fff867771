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
    assert sweep.parse_vary("x=2:9:1").values == (2.0,)
    for bad, message in (("eps", "NAME=START"), ("eps=0:1", "START:STOP:COUNT"), ("eps=0:1:2.5", "whole number"),
                         ("eps=0:1:0", "whole number"), ("eps=a,b", "expected a number")):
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


def test_nothing_to_vary_is_refused(tmp_path, capsys):
    assert main(["sweep", str(_study(tmp_path)), "--out", str(tmp_path)]) == 101
    assert "nothing to vary" in capsys.readouterr().err


def test_the_shipped_study_varies_the_amplitude_and_the_initial_curvature():
    the_study = sweep.study(SCENES / "critical_length_sweep.toml")
    names = {a.name: a.values for a in the_study.axes}
    assert names["eps"][0] == 0 and names["eps"][-1] == 0.5
    assert names["solution.initial_curvature"][0] == 0.1 and names["solution.initial_curvature"][-1] == pytest.approx(0.4)
    assert "stability" in the_study.want


def test_keep_points_writes_each_points_folder_under_its_hash(tmp_path):
    the_study = sweep.study(_study(tmp_path), ["amp=0,0.2"])
    table, _ = sweep.run_sweep(the_study, tmp_path / "kept", workers=1, keep_points=True)
    for row in table:
        assert (tmp_path / "kept" / "twisted" / "point-tables" / row["point"] / "summary.json").is_file()
    plain, _ = sweep.run_sweep(the_study, tmp_path / "plain", workers=1)
    assert not (tmp_path / "plain" / "twisted" / "point-tables").exists()
