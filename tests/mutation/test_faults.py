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


def test_no_guard_name_is_assigned_twice():
    """A second `VERDICTS = ...` silently moved nine stability faults onto another file's tests, where
    they survived: every module-level name of faults.py is bound once."""
    import ast
    from pathlib import Path

    tree = ast.parse((Path(__file__).parent / "faults.py").read_text())
    names = [target.id for node in tree.body if isinstance(node, ast.Assign) for target in node.targets
             if isinstance(target, ast.Name)]
    assert sorted({n for n in names if names.count(n) > 1}) == []
