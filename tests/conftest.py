"""Hypothesis settings profiles: `ci` (the default, fixed seeds) and `thorough`; the test process's limits.

Every test runs under a memory limit (RLIMIT_AS, `RODS_TEST_MEMORY_GB`, default 4) and a time limit
per phase (setup, call, teardown: `RODS_TEST_SECONDS`, default 600), so that a runaway allocation is
a MemoryError in the failing test and a runaway loop a failure naming its limit, not a process killed
by the kernel or a guard's timeout (issue 32: a fault was "caught" only by the kernel at 24 GB).
"""
import contextlib
import io
import os
import resource
import signal

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("ci", max_examples=12, derandomize=True, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.register_profile("thorough", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

MEMORY_BYTES = int(float(os.environ.get("RODS_TEST_MEMORY_GB", "4")) * 2 ** 30)
PHASE_SECONDS = int(os.environ.get("RODS_TEST_SECONDS", "600"))


def limit_memory(limit=MEMORY_BYTES):
    """Lower the address-space limit to `limit` (never raise it): children (sweep workers) inherit it."""
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    wanted = limit if hard == resource.RLIM_INFINITY else min(limit, hard)
    if soft == resource.RLIM_INFINITY or soft > wanted:
        resource.setrlimit(resource.RLIMIT_AS, (wanted, hard))


limit_memory()


def _over_time(signum, frame):
    pytest.fail(f"over the time limit of {PHASE_SECONDS} s per test phase (RODS_TEST_SECONDS)", pytrace=True)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """Setup, call and teardown each under the alarm (SIGALRM: the main thread, where pytest runs tests)."""
    previous = signal.signal(signal.SIGALRM, _over_time)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item):
    signal.alarm(PHASE_SECONDS)
    yield
    signal.alarm(0)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    signal.alarm(PHASE_SECONDS)
    yield
    signal.alarm(0)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_teardown(item, nextitem):
    signal.alarm(PHASE_SECONDS)
    yield
    signal.alarm(0)


@pytest.fixture(scope="session")
def reproduced(tmp_path_factory):
    """`rods reproduce` run once for the session: (its exit status, its printed lines, its output folder).

    The tests of its console, of every shipped summary and of check.json read this one run."""
    from rods.cli import main

    out, printed = tmp_path_factory.mktemp("reproduce"), io.StringIO()
    with contextlib.redirect_stdout(printed):
        status = main(["reproduce", "--out", str(out)])
    return status, printed.getvalue().strip().splitlines(), out
