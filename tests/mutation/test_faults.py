"""The planted faults stay plantable: each changes exactly one place of today's code, and they are many."""
from pathlib import Path

import pytest

from tests.mutation.faults import FAULTS

ROOT = Path(__file__).resolve().parents[2]


def test_there_are_at_least_thirty_distinct_faults():
    assert len(FAULTS) >= 30 and len({f.id for f in FAULTS}) == len(FAULTS)


@pytest.mark.parametrize("fault", FAULTS, ids=lambda f: f.id)
def test_each_fault_changes_one_place_and_names_existing_guards(fault):
    assert (ROOT / fault.path).read_text().count(fault.old) == 1
    assert fault.old != fault.new and fault.guards
    for guard in fault.guards:
        assert not isinstance(guard, str) or (ROOT / guard.split("::")[0]).is_file()  # a file, or a test in one
