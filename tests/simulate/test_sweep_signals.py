"""A local sweep stopped by a signal: one line, the exit status of the signal, every stored point kept,
and no worker outliving the sweep (the caller's pipes close). Each test waits for the first stored
point, then signals: what it asserts does not depend on how far the sweep got."""
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.simulate.test_sweep import STUDY

ROOT = Path(__file__).resolve().parents[2]


def _as_from_a_terminal():
    """SIGINT as a terminal's foreground job has it: a test run in the background (nohup ... &) ignores it,
    and a child inherits that, so Ctrl-C would never reach the sweep."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _started(tmp_path):
    """A sweep of many points in a child process, once its first point is stored."""
    scene = tmp_path / "twisted.toml"
    scene.write_text(STUDY)
    child = subprocess.Popen([sys.executable, "-m", "rods", "sweep", str(scene), "--vary", "amp=0:0.4:400", "--workers", "2",
                              "--out", str(tmp_path / "out")], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, preexec_fn=_as_from_a_terminal)
    points = tmp_path / "out" / "twisted" / "points"
    deadline = time.monotonic() + 600  # generous: a loaded machine starts its pool slowly
    while not (points.is_dir() and any(points.glob("*.json"))):
        assert child.poll() is None and time.monotonic() < deadline, "the sweep did not store a point"
        time.sleep(0.05)
    return child, points


@pytest.mark.parametrize("signal_number, status, name", [(signal.SIGINT, 130, "Ctrl-C"), (signal.SIGTERM, 143, "SIGTERM")])
def test_ctrl_c_and_sigterm_stop_the_sweep_in_one_line(tmp_path, signal_number, status, name):
    child, points = _started(tmp_path)
    child.send_signal(signal_number)
    out, err = child.communicate(timeout=300)  # returns once every holder of the pipes is gone: the workers too
    stored = len(list(points.glob("*.json")))
    assert child.returncode == status
    assert err == (f"rods sweep: stopped by {name}: {stored} of 400 points are stored under {points}; "
                   "the same command resumes from them\n")
    assert "Traceback" not in out and not (tmp_path / "out" / "twisted" / "sweep.csv").exists()
    assert not [p for p in points.iterdir() if p.suffix != ".json"]  # no half-written row


def test_workers_do_not_outlive_a_killed_sweep(tmp_path):
    child, _ = _started(tmp_path)
    child.send_signal(signal.SIGKILL)
    child.communicate(timeout=300)  # a surviving worker would hold stdout open: this would time out
    assert child.returncode == -signal.SIGKILL
