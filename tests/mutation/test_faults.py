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


@pytest.mark.parametrize("groups", [1, 5, 8])
def test_k_consecutive_commits_judge_every_fault_once(groups):
    """The sampled mode's groups partition the faults: the K groups that K consecutive commits pick cover
    each fault exactly once, and each group mixes the modules (no group is one guard file's faults)."""
    from tests.mutation.run import chosen

    picked = [f.id for group in range(groups) for f in chosen(FAULTS, groups=groups, group=group)]
    assert sorted(picked) == sorted(f.id for f in FAULTS)
    sizes = [len(chosen(FAULTS, groups=groups, group=group)) for group in range(groups)]
    assert max(sizes) - min(sizes) <= 1
    for group in range(groups if groups > 1 else 0):
        assert len({f.path for f in chosen(FAULTS, groups=groups, group=group)}) >= 5
    assert chosen(FAULTS, only=["t2-vacuous"], groups=groups, group=0)[0].id == "t2-vacuous"
    assert len(chosen(FAULTS)) == len(FAULTS)  # no option: every fault


def test_the_process_limits_are_set_for_the_tests():
    """tests/conftest.py: an address-space limit of a few GB, so that a runaway allocation fails its test."""
    import resource

    import numpy

    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    assert soft != resource.RLIM_INFINITY and soft <= 16 * 2 ** 30
    with pytest.raises(MemoryError):
        numpy.empty(soft // 8 + 1)
