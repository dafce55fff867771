"""Mutation suite: plant each fault of tests/mutation/faults.py in a copy of the project and run its guards.

    python -m tests.mutation.run [--jobs N] [--report FILE] [--only ID ...] [--groups K [--group G]]

With no option every fault is judged. `--groups K` judges one of K groups (fault i is in group
i mod K, so each group mixes the modules): group G, by default the commit count of HEAD mod K, so
that K consecutive commits judge every fault once (CI: K = 8, about a fifth of an hour on 2 cores).

Each fault is applied to its own copy (the tracked and untracked, not ignored, files; `shared/`
linked beside it, as in a clone), generated/ is rewritten where the fault asks, and the fault's
guards run there; a guard that fails catches the fault. The unmutated copy must pass every guard
first, or nothing is judged. The report is JSON: {"mutations": [{"id", "description",
"caught_by"}], "caught": N, "total": M}; the exit status is 1 unless every fault is caught.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from tests.mutation.faults import FAULTS

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"
GUARD_SECONDS = 900


def project_files():
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, check=True,
                            capture_output=True, text=True).stdout.split("\n")
    return [name for name in listed if name and (ROOT / name).is_file()]


def copy_project(destination):
    """A copy of the project in destination/main, with shared/ beside it when the checkout has one."""
    target = destination / "main"
    for name in project_files():
        path = target / name
        path.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, path)
    if SHARED.exists():
        (destination / "shared").symlink_to(SHARED)
    return target


def apply(fault, project):
    path = project / fault.path
    text = path.read_text()
    if text.count(fault.old) != 1:
        raise ValueError(f"{fault.id}: {fault.path} holds {text.count(fault.old)} copies of the text to change")
    path.write_text(text.replace(fault.old, fault.new))


def _environment(project):
    environment = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
    environment["PYTHONPATH"] = str(project)
    environment["PYTHONDONTWRITEBYTECODE"] = "1"
    return environment


def run_guard(guard, project):
    """True when the guard passes on this copy."""
    if isinstance(guard, str):
        command = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", guard]
    else:
        command = [sys.executable, "-m", "rods", *guard[1:]]
    try:
        done = subprocess.run(command, cwd=project, env=_environment(project), capture_output=True, text=True,
                              timeout=GUARD_SECONDS)
    except subprocess.TimeoutExpired:  # the tests' own per-phase limit (tests/conftest.py) should have said so first
        print(f"mutation: guard {_name(guard)} in {project.parent.name} over {GUARD_SECONDS} s", file=sys.stderr)
        return False
    if done.returncode != 0 and project.parent.name.startswith("unmutated-"):  # say why, or nothing can be fixed
        print(f"mutation: unmutated guard {_name(guard)}:\n{done.stdout[-3000:]}{done.stderr[-1000:]}", file=sys.stderr)
    return done.returncode == 0


def _name(guard):
    return guard if isinstance(guard, str) else " ".join(guard)


def judge(fault, scratch):
    """The first guard that caught the fault (the regeneration counts when the derivation itself refuses)."""
    folder = Path(tempfile.mkdtemp(dir=scratch, prefix=f"{fault.id}-"))
    project = copy_project(folder)
    apply(fault, project)
    caught = []
    if fault.regenerate:
        done = subprocess.run([sys.executable, "-m", "rods", "derive"], cwd=project, env=_environment(project),
                              capture_output=True, text=True, timeout=GUARD_SECONDS)
        if done.returncode != 0:
            caught.append("rods derive (the derivation's own guards refuse)")
    for guard in fault.guards if not caught else ():
        if not run_guard(guard, project):  # the first guard that fails is enough: the rest would only cost time
            caught.append(_name(guard))
            break
    shutil.rmtree(folder, ignore_errors=True)
    return {"id": fault.id, "description": fault.description, "caught_by": caught}


def commit_count():
    """The number of commits up to HEAD (0 outside a git checkout): what picks the group."""
    done = subprocess.run(["git", "rev-list", "--count", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    return int(done.stdout.strip()) if done.returncode == 0 and done.stdout.strip().isdigit() else 0


def chosen(faults, only=None, groups=None, group=None):
    """The faults to judge: `only` by id, else group `group` of `groups` (fault i in group i mod groups)."""
    if only:
        return [f for f in faults if f.id in only]
    if not groups:
        return list(faults)
    group = commit_count() % groups if group is None else group
    return [f for i, f in enumerate(faults) if i % groups == group]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m tests.mutation.run", description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="faults judged at once (default: the cores)")
    parser.add_argument("--report", default="out/mutation.json", help="the JSON report (default: out/mutation.json)")
    parser.add_argument("--only", nargs="*", help="judge only these fault ids")
    parser.add_argument("--groups", type=int, help="judge one of this many groups of the faults")
    parser.add_argument("--group", type=int, help="which group (default: the commit count of HEAD mod --groups)")
    args = parser.parse_args(argv)
    if args.groups is not None and (args.groups < 1 or args.group is not None and not 0 <= args.group < args.groups):
        parser.error(f"--groups {args.groups} --group {args.group}: need groups >= 1 and 0 <= group < groups")
    faults = chosen(FAULTS, args.only, args.groups, args.group)
    if args.groups:
        group = commit_count() % args.groups if args.group is None else args.group
        print(f"mutation: group {group} of {args.groups}: {len(faults)} of {len(FAULTS)} faults")
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="rods-mutation-") as scratch:
        scratch = Path(scratch)
        clean = copy_project(Path(tempfile.mkdtemp(dir=scratch, prefix="unmutated-")))
        guards = list(dict.fromkeys(guard for fault in faults for guard in fault.guards))
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            passing = list(pool.map(lambda guard: run_guard(guard, clean), guards))
        failing = [_name(g) for g, ok in zip(guards, passing) if not ok]
        if failing:
            print(f"mutation: the unmutated project fails {', '.join(failing)}; nothing judged", file=sys.stderr)
            return 2
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            rows = list(pool.map(lambda fault: judge(fault, scratch), faults))
    caught = sum(1 for row in rows if row["caught_by"])
    report = {"mutations": rows, "caught": caught, "total": len(rows), "seconds": round(time.perf_counter() - started, 1)}
    Path(args.report).parent.mkdir(parents=True, exist_ok=True)
    Path(args.report).write_text(json.dumps(report, indent=2) + "\n")
    for row in rows:
        print(f"  {'caught' if row['caught_by'] else 'SURVIVED':8s} {row['id']:30s} {', '.join(row['caught_by']) or row['description']}")
    print(f"mutation: {caught} of {len(rows)} faults caught in {report['seconds']} s; report in {args.report}")
    return 0 if caught == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
