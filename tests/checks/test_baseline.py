"""The baseline records what each judge computed, not only what it said: a weakened judge moves it.

The fingerprint is a hash of canonical text (status, layer, steps, number of residuals, threshold,
the residual by its decade), so it is the same on every machine and under every PYTHONHASHSEED.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

from checks import report, solutions, theorems
from checks.solutions import VERIFIED, check_integrated, check_solution, paper_solutions

ROOT = Path(__file__).resolve().parents[2]
STRAIGHT = {solution.name: solution for solution in paper_solutions()}["straight twisted rod"]


def _moved(folder, before, after, section="solutions"):
    """The sentences compare_baseline prints for `after` against a baseline recorded from `before`."""
    return report.compare_baseline(report.baseline({section: after}), _written(folder, report.baseline({section: before})))


def _written(folder, recorded):
    path = folder / "baseline.json"
    path.write_text(json.dumps(recorded))
    return path


def test_a_vector_check_that_drops_the_director_equations_still_verifies_but_moves_the_baseline(monkeypatch, tmp_path):
    honest = check_solution(STRAIGHT)
    full = solutions.vector_residuals(STRAIGHT)
    monkeypatch.setattr(solutions, "vector_residuals", lambda solution: full[:6])  # F' = 0 and M' = F x d3 only
    weakened = check_solution(STRAIGHT)
    assert [row["status"] for row in weakened] == [row["status"] for row in honest] == [VERIFIED, VERIFIED]
    changes = _moved(tmp_path, honest, weakened)
    assert changes == [f"solutions {STRAIGHT.name}: vector form: still verified, but what the judge computed changed "
                       f"(fingerprint {report.fingerprint(honest[1])} -> {report.fingerprint(weakened[1])})"]


def test_a_looser_threshold_or_fewer_components_moves_the_baseline(tmp_path):
    honest = check_integrated(STRAIGHT)
    loose = dict(honest, threshold="1e-15")  # what integrated-tolerance-loose would record
    fewer = check_solution(STRAIGHT)[0]
    assert _moved(tmp_path, [honest], [loose]) and report.fingerprint(dict(fewer, residuals=3)) != report.fingerprint(fewer)


def test_a_theorem_with_a_step_left_out_moves_the_baseline(tmp_path):
    honest = theorems.t3_circular_helix()
    statement, checked = honest["detail"].split(" Checked: ")
    shorter = dict(honest, detail=statement + " Checked: " + "; ".join(checked.split("; ")[:-1]), residuals=4)
    assert shorter["status"] == honest["status"] and _moved(tmp_path, [honest], [shorter], "theorems")


def test_the_fingerprint_holds_the_residual_by_its_decade_never_its_float_bits():
    row = {"name": "r", "status": VERIFIED, "method": "numeric", "detail": "", "max_residual": 6.16e-33}
    same = dict(row, max_residual=6.1600000001e-33)
    assert report.fingerprint(row) == report.fingerprint(same) == report.fingerprint(dict(row, max_residual=2e-33))
    assert report.fingerprint(dict(row, max_residual=6.16e-20)) != report.fingerprint(row)
    assert [report.decade(x) for x in (None, 0.0, 6.16e-33, 1e-5)] == ["-", "0", "1e-33", "1e-5"]


def test_a_baseline_without_fingerprints_is_reported_not_accepted(tmp_path):
    honest = theorems.t4_free_standing()
    old = _written(tmp_path, {"theorems": {honest["name"]: honest["status"]}})
    changes = report.compare_baseline(report.baseline({"theorems": [honest]}), old)
    assert len(changes) == 1 and "fingerprint not recorded ->" in changes[0]


def _baselines_under(runs):
    """`rods check --equations --theorems --write-baseline path` under each {path: PYTHONHASHSEED}, side by side."""
    started = {path: subprocess.Popen([sys.executable, "-m", "rods", "check", "--equations", "--theorems", "--quiet",
                                       "--write-baseline", str(path)], cwd=ROOT, env=dict(os.environ, PYTHONHASHSEED=str(seed)),
                                      stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for path, seed in runs.items()}
    for process in started.values():
        assert process.wait() == 0, process.stderr.read()
        process.stderr.close()
    return [path.read_bytes() for path in runs]


def test_the_baseline_is_byte_stable_across_hash_seeds_and_matches_the_shipped_one(tmp_path):
    first, second = _baselines_under({tmp_path / "a.json": 0, tmp_path / "b.json": 4242})
    assert first == second
    shipped = json.loads((ROOT / "checks" / "baseline.json").read_text())
    written = json.loads(first)
    assert {name: shipped[name] for name in written} == written
