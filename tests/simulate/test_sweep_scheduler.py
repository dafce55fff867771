"""rods sweep --scheduler against what a mistaken address finds: one line each, exit 101, within its
stated wait. Every server here is started by the test on 127.0.0.1 and ends with it."""
import contextlib
import socket
import socketserver
import threading
import time

import pytest

from rods.cli import main, parser
from simulate import cluster, sweep
from tests.simulate.test_sweep import _study

distributed = pytest.importorskip("distributed")


class _WebServer(socketserver.BaseRequestHandler):
    """A web server's answer to bytes that are not HTTP: 400, as the Dask dashboard's port gives."""

    def handle(self):
        self.request.settimeout(5)
        self.request.recv(65536)
        self.request.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")
        with contextlib.suppress(OSError):  # until the client hangs up, so that no reset eats the answer
            while self.request.recv(65536):
                pass


@contextlib.contextmanager
def _web_server():
    server = socketserver.ThreadingTCPServer(("127.0.0.1", 0), _WebServer)
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        yield f"tcp://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


@contextlib.contextmanager
def _silent_port():
    """A port whose connections the kernel accepts (the backlog) and nobody ever answers."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    try:
        yield f"tcp://127.0.0.1:{listener.getsockname()[1]}"
    finally:
        listener.close()


@contextlib.contextmanager
def _cluster(workers):
    """A dask.distributed scheduler on 127.0.0.1 with `workers` in-process workers."""
    with distributed.LocalCluster(n_workers=workers, processes=False, threads_per_worker=1, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as local:
        yield local


BOUND = 30  # seconds: a sweep that has not refused by then has hung (as Dask's Client did, past 4 minutes)


def _refused(tmp_path, capsys, address, *extra):
    """The one line on stderr and the seconds of a sweep refused for its --scheduler (exit 101), run in a
    thread so that a hang fails the test after BOUND seconds instead of holding the suite."""
    arguments = ["sweep", str(_study(tmp_path)), "--vary", "amp=0,0.1", "--scheduler", address, *extra,
                 "--out", str(tmp_path / "o")]
    ended = []

    def sweep_of_it():
        try:
            ended.append(main(arguments))
        except BaseException as error:  # noqa: BLE001  a traceback the user would see: the test's failure
            ended.append(error)

    started = time.monotonic()
    run = threading.Thread(target=sweep_of_it, daemon=True)
    run.start()
    run.join(BOUND)
    seconds = time.monotonic() - started
    assert not run.is_alive(), f"--scheduler {address}: no answer after {BOUND} s"
    status = ended[0]
    assert not isinstance(status, BaseException), f"--scheduler {address}: {type(status).__name__}: {status}"
    out, err = capsys.readouterr()
    err = err.strip()
    assert status == 101 and len(err.splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "o" / "twisted" / "points").exists()  # no point was run
    return err, seconds, out


def test_a_web_server_is_refused_for_not_speaking_dasks_protocol(tmp_path, capsys):
    with _web_server() as address:
        err, seconds, _ = _refused(tmp_path, capsys, address)
    assert err.startswith(f"error: rods sweep --scheduler {address}: does not speak Dask's protocol") and seconds < cluster.ANSWER_SECONDS  # its first bytes, not the deadline


def test_a_port_that_never_answers_is_refused_after_five_seconds(tmp_path, capsys):
    with _silent_port() as address:
        err, seconds, _ = _refused(tmp_path, capsys, address)
    assert err == (f"error: rods sweep --scheduler {address}: accepted the connection but gave no Dask handshake "
                   f"within {cluster.ANSWER_SECONDS} s (not a Dask scheduler?)")
    assert cluster.ANSWER_SECONDS - 0.5 < seconds < cluster.ANSWER_SECONDS + BOUND  # it waited the deadline, and no longer than a hang


def test_a_scheduler_without_workers_is_refused_after_the_stated_wait(tmp_path, capsys):
    with _cluster(0) as local:
        address = local.scheduler_address
        err, seconds, out = _refused(tmp_path, capsys, address, "--worker-wait", "1.5")
    assert err == (f"error: rods sweep --scheduler {address}: the scheduler has no worker after 1.5 s: start one "
                   f"(dask worker {address}) or wait longer (--worker-wait SECONDS)")
    assert 1.4 < seconds < 1.5 + BOUND  # it waited the stated 1.5 s, and ended
    assert (f"rods sweep --scheduler {address}: no worker yet; waiting up to 1.5 s for one (--worker-wait SECONDS)"
            in out.splitlines())


def test_a_workers_address_is_refused_as_not_a_scheduler(tmp_path, capsys):
    with _cluster(1) as local:
        address = next(iter(local.workers.values())).address
        err, _, _ = _refused(tmp_path, capsys, address)
    assert err.startswith(f"error: rods sweep --scheduler {address}: speaks Dask's protocol but is a Worker")


@pytest.mark.parametrize("address", ["", "  "])
def test_an_empty_address_is_refused_before_any_work(tmp_path, capsys, monkeypatch, address):
    monkeypatch.setattr(sweep, "grid", lambda *a: pytest.fail("work began"))
    err, _, _ = _refused(tmp_path, capsys, address)
    assert err.startswith(f"error: rods sweep --scheduler {address!r}: an empty address (an unset shell variable?)")


def test_a_scheduler_with_a_worker_runs_the_sweep(tmp_path):
    the_study = sweep.study(_study(tmp_path), ["amp=0,0.1"])
    local, _ = sweep.run_sweep(the_study, tmp_path / "local", workers=1)
    with _cluster(1) as dask:
        remote, _ = sweep.run_sweep(the_study, tmp_path / "dask", scheduler=dask.scheduler_address, worker_seconds=5)
    assert [row["status"] for row in remote] == ["ok", "ok"]
    assert [row["point"] for row in remote] == [row["point"] for row in local]


def test_the_help_states_the_waits():
    text = " ".join(parser()._subparsers._group_actions[0].choices["sweep"].format_help().split())
    assert f"within {cluster.ANSWER_SECONDS} s" in text and f"(default: {cluster.WORKER_SECONDS})" in text


LOADED = 300  # seconds: a bound on a child's start and stop on a machine at load average 25


@contextlib.contextmanager
def _sweep_waiting_for_a_worker(tmp_path, address):
    """A `rods sweep --scheduler` child process, once it says it waits for a worker; killed however the test ends."""
    import os
    import queue
    import subprocess
    import sys

    from tests.simulate.test_sweep_signals import ROOT, _as_from_a_terminal

    child = subprocess.Popen([sys.executable, "-m", "rods", "sweep", str(_study(tmp_path)), "--vary", "amp=0,0.1",
                              "--scheduler", address, "--worker-wait", "3600", "--out", str(tmp_path / "o")],
                             cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env={**os.environ, "PYTHONUNBUFFERED": "1"}, preexec_fn=_as_from_a_terminal)
    lines = queue.Queue()
    reader = threading.Thread(target=lambda: [lines.put(line) for line in child.stdout] and None, daemon=True)
    try:
        reader.start()
        deadline = time.monotonic() + LOADED
        while True:  # the child is waiting for a worker (bounded: a child that never says so fails the test)
            try:
                line = lines.get(timeout=max(0.1, deadline - time.monotonic()))
            except queue.Empty:
                pytest.fail(f"the sweep did not say it waits for a worker within {LOADED} s")
            if "no worker yet" in line:
                break
        yield child
    finally:
        child.kill()
        child.wait(timeout=LOADED)
        reader.join(timeout=LOADED)


def _stderr_of(child):
    """What the child wrote on stderr, once it ended (within LOADED seconds)."""
    child.wait(timeout=LOADED)
    return child.stderr.read()


def test_ctrl_c_while_waiting_for_a_worker_is_one_line_and_exit_130(tmp_path):
    import signal

    with _cluster(0) as local, _sweep_waiting_for_a_worker(tmp_path, local.scheduler_address) as child:
        child.send_signal(signal.SIGINT)
        err = _stderr_of(child)
    assert child.returncode == 130
    assert err == (f"rods sweep: stopped by Ctrl-C: 0 of 2 points are stored under {tmp_path / 'o' / 'twisted' / 'points'}; "
                   "the same command resumes from them\n")


def test_a_scheduler_that_goes_away_during_the_wait_is_one_line_and_exit_101(tmp_path):
    with _cluster(0) as local:
        address = local.scheduler_address
        with _sweep_waiting_for_a_worker(tmp_path, address) as child:
            local.close()  # the scheduler goes away while the sweep waits for a worker
            err = _stderr_of(child)
    assert child.returncode == 101 and "Traceback" not in err and len(err.splitlines()) == 1
    assert err.startswith(f"error: rods sweep --scheduler {address}: the scheduler went away while waiting for a worker")
