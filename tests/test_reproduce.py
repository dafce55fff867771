"""What one `rods reproduce` writes (the session fixture `reproduced`): its console, every shipped
summary as strict JSON, every check row of check.json, the michell figure and the two closed-rod
studies. Kept in one file so that a guard that names another test file does not pay for the run."""
import json
import math

import rods
from simulate.solvers import closed_stability as closed
from tests.simulate.scenes import SHIPPED
from tests.simulate.test_bad_input import strict_json
from tests.simulate.test_closed_stability import ring


def test_reproduce_runs_everything_and_fits_on_one_screen(reproduced):
    status, lines, out = reproduced
    assert status == 0, "\n".join(lines)
    assert len(lines) <= 40 and lines[-1] == "reproduce: ok"  # one terminal screen
    assert (out / "check.json").exists() and (out / "fig2b" / "centerline.csv").exists()
    assert (out / "fig2c" / "figure.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_every_shipped_summary_is_strict_json(reproduced):
    out = reproduced[2]
    names = sorted(path.stem for path in SHIPPED.glob("*.toml"))
    assert names and all((out / name / "summary.json").exists() for name in names), names
    for name in names:
        strict_json((out / name / "summary.json").read_text())


def test_every_check_row_in_the_json_is_verified_with_its_fields(reproduced):
    report = json.loads((reproduced[2] / "check.json").read_text())  # rods reproduce ran every section
    assert set(report) == {"equations", "solutions", "theorems", "beyond", "general"}
    for row in report["solutions"] + report["theorems"] + report["beyond"] + report["general"]:
        assert {"name", "status", "method", "max_residual", "detail"} <= set(row)
        assert set(row) <= {"name", "status", "method", "max_residual", "detail", "residuals", "threshold"}
        assert isinstance(row["residuals"], int) and row["residuals"] > 0  # what the fingerprint counts
        assert row["status"] == "verified"


def test_the_michell_scene_asks_for_its_figure_and_gets_it_only_then(reproduced):
    _, _, out = reproduced
    drawn = (out / "michell" / "stability.png").read_bytes()
    assert drawn.startswith(b"\x89PNG\r\n\x1a\n")
    assert rods.compute(rods.load(SHIPPED / "michell.toml")).stability_figure == drawn  # the same bytes again
    assert rods.compute(rods.load(SHIPPED / "michell.toml"), want=["stability"]).stability_figure is None


def _study_rows(reproduced, name):
    """The rows of a shipped study as `rods reproduce` ran it, in grid order, every one ok."""
    status, _, out = reproduced
    rows = json.loads((out / "sweeps" / name / "sweep.json").read_text())["rows"]
    assert status == 0 and rows and all(row["status"] == "ok" for row in rows)
    return rows


def test_the_inhomogeneity_study_meets_michell_at_amplitude_zero_and_falls_below_it(reproduced):
    rows = _study_rows(reproduced, "ring_inhomogeneity_sweep")
    assert rows[0]["solution.a0"] == 0
    assert abs(rows[0]["critical_torsional_moment"] / math.sqrt(3) - 1) <= 1e-10
    critical = [row["critical_torsional_moment"] for row in rows]
    assert rows[-1]["solution.a0"] > 0 and critical[-1] < math.sqrt(3) - 0.1
    assert all(later < earlier for earlier, later in zip(critical, critical[1:]))  # the softer, the sooner


def test_the_soft_spot_study_starts_at_the_homogeneous_ring_and_stays_stable(reproduced):
    """Depth 0 is a homogeneous ring of length 50 (the (ring) family gives the same lowest eigenvalue);
    the deepest spots of the study lower the lowest eigenvalue but leave the ring stable, by both methods."""
    rows = _study_rows(reproduced, "soft_spot_depth_sweep")
    homogeneous = closed.spectral(ring(0.0, curvature=2 * math.pi / 50, twisting=lambda x: 1.5 + 0 * x))
    assert rows[0]["depth"] == 0 and abs(rows[0]["lowest_eigenvalues[0]"] - homogeneous.eigenvalues[0]) <= 1e-9
    assert rows[-1]["depth"] >= 0.7
    for row in rows:
        assert row["closed_stable"] is True and row["constrained_index"] == 0 == row["constrained_index_by_monodromy"]
    assert 0 < rows[-1]["lowest_eigenvalues[0]"] < rows[0]["lowest_eigenvalues[0]"] - 0.1
