"""Ctrl-C and SIGTERM anywhere in a command: one line, exit 130 / 143, handled once at the CLI's top level;
`rods reproduce` stops at the first stopped step. Bad option values are one line each."""
import os
import signal

import pytest

from rods import cli
from rods.cli import main


def _interrupt(*args, **kwargs):
    raise KeyboardInterrupt


@pytest.mark.parametrize("arguments, patch", [
    (["check", "--equations"], ("checks.equations", "audit")),
    (["derive", "--check"], ("derive.registry", "derivation")),
    (["reproduce", "--out", "{tmp}"], ("checks.equations", "audit")),
])
def test_ctrl_c_in_a_symbolic_command_is_one_line_and_exit_130(tmp_path, capsys, monkeypatch, arguments, patch):
    import importlib

    monkeypatch.setattr(importlib.import_module(patch[0]), patch[1], _interrupt)  # as sympy is, deep in the work
    status = main([a.replace("{tmp}", str(tmp_path / "o")) for a in arguments])
    err = capsys.readouterr().err
    assert status == 130 and err == f"rods {arguments[0]}: stopped by Ctrl-C\n"


@pytest.fixture
def _steps(monkeypatch):
    """rods reproduce with its steps replaced: the calls made, in order."""
    calls = []
    monkeypatch.setattr(cli, "_derive", lambda args: calls.append("derive") or 0)
    monkeypatch.setattr(cli, "_check", lambda args: calls.append("check") or 0)
    return calls


def test_reproduce_stops_at_a_study_stopped_by_sigterm(tmp_path, capsys, monkeypatch, _steps):
    monkeypatch.setattr(cli, "_scene", lambda args: _steps.append("scene") or 0)
    monkeypatch.setattr(cli, "_sweep", lambda args: _steps.append(args.file.name) or 143)
    assert main(["reproduce", "--out", str(tmp_path / "o")]) == 143
    assert _steps[:3] == ["derive", "check", "scene"] and len(_steps) == 4  # the first study, not the next ones
    assert "reproduce:" not in capsys.readouterr().out


def test_sigterm_between_the_steps_of_reproduce_stops_it_at_once(tmp_path, capsys, monkeypatch, _steps):
    seen = []
    previous = signal.signal(signal.SIGTERM, lambda *a: seen.append("outside"))  # the old code would go on past it

    def scenes_then_sigterm(args):
        _steps.append("scene")
        os.kill(os.getpid(), signal.SIGTERM)  # outside any step's own handler
        return 0

    monkeypatch.setattr(cli, "_scene", scenes_then_sigterm)
    monkeypatch.setattr(cli, "_sweep", lambda args: _steps.append("sweep") or 0)
    try:
        status = main(["reproduce", "--out", str(tmp_path / "o")])
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert status == 143 and seen == [] and "sweep" not in _steps
    assert capsys.readouterr().err == "rods reproduce: stopped by SIGTERM\n"


def test_a_second_signal_during_the_first_ones_cleanup_does_not_break_it_off():
    cleaned = []
    with pytest.raises(KeyboardInterrupt):
        with cli._signals_as_interrupt() as received:
            try:
                os.kill(os.getpid(), signal.SIGTERM)
            finally:
                os.kill(os.getpid(), signal.SIGTERM)  # a second SIGTERM while the workers are being ended
                cleaned.append("whole")
    assert cleaned == ["whole"] and received == [signal.SIGTERM, signal.SIGTERM]


@pytest.mark.parametrize("value, problem", [
    ("0", "must be from 1 to"), ("-1", "must be from 1 to"), ("100000", "must be from 1 to"), ("two", "expected a whole"),
])
def test_a_bad_number_of_workers_is_one_line(capsys, value, problem):
    with pytest.raises(SystemExit) as stop:
        main(["sweep", "study.toml", "--workers", value])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and len(err.splitlines()) == 1
    assert err.startswith(f"rods sweep: error: argument --workers: {problem}") and "usage" not in err
    assert f"{4 * (os.cpu_count() or 1)} (4 per core)" in err or problem == "expected a whole"


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "1e9", "86401"])
def test_a_bad_worker_wait_is_one_line(capsys, value):
    with pytest.raises(SystemExit) as stop:
        main(["sweep", "study.toml", "--scheduler", "tcp://127.0.0.1:1", "--worker-wait", value])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and len(err.splitlines()) == 1
    assert err.startswith("rods sweep: error: argument --worker-wait: must be more than 0 and at most 86400 seconds")


def test_the_help_states_the_bound_of_workers():
    text = " ".join(cli.parser()._subparsers._group_actions[0].choices["sweep"].format_help().split())
    assert f"at most 4 per core, {4 * (os.cpu_count() or 1)} here" in text and "at most 86400, a day (default: 60)" in text
