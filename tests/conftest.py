"""Hypothesis settings profiles: `ci` (the default, fixed seeds) and `thorough`."""
import contextlib
import io
import os

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("ci", max_examples=12, derandomize=True, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.register_profile("thorough", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(scope="session")
def reproduced(tmp_path_factory):
    """`rods reproduce` run once for the session: (its exit status, its printed lines, its output folder).

    The tests of its console, of every shipped summary and of check.json read this one run."""
    from rods.cli import main

    out, printed = tmp_path_factory.mktemp("reproduce"), io.StringIO()
    with contextlib.redirect_stdout(printed):
        status = main(["reproduce", "--out", str(out)])
    return status, printed.getvalue().strip().splitlines(), out
