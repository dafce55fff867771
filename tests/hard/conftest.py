"""Hard cases report what they achieved: a table at the end of the run (error, the bound it met)."""
import pytest

ACHIEVED = []


@pytest.fixture
def achieved(request):
    """achieved(quantity, error, bound): record one measured error against the bound it is asserted under."""
    def record(quantity, error, bound):
        ACHIEVED.append((request.node.name, quantity, float(error), float(bound)))
        request.node.user_properties.append((quantity, float(error)))
        assert error <= bound, f"{quantity}: error {error:.3g} above {bound:.3g}"
    return record


def pytest_terminal_summary(terminalreporter):
    if not ACHIEVED:
        return
    terminalreporter.section("hard cases: achieved errors")
    for test, quantity, error, bound in ACHIEVED:
        terminalreporter.write_line(f"{test[-60:]:60s} {quantity[:44]:44s} {error:10.3g} <= {bound:.3g}")
