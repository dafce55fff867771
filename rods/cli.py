"""`rods derive | check | scene | bench | reproduce`: parse the arguments and call into the packages."""
import argparse
import contextlib
import signal
import sys
import time


def _derive(args):
    from pathlib import Path

    from rods.outputs import FOLDER

    # only a folder to be created must be writable: an existing one is written where a file changed, if anywhere
    created = args.out is not None and not Path(args.out).exists()
    if not args.check and not args.explain and _refused("derive", [("--out", args.out, FOLDER, created)]):
        return 2
    from derive.registry import derivation, labels, lineage
    from derive.latex import latex

    if args.explain:
        if args.explain not in labels():  # answered from the chain's labels, before the derivation runs
            import difflib

            near = difflib.get_close_matches(args.explain, labels(), n=3, cutoff=0.5)
            # the nearest labels, or all of them when none is near
            hint = f"; did you mean {', '.join(near)}?" if near else f" (it takes any of: {', '.join(labels())})"
            print(f"rods derive: no step labelled {args.explain!r}{hint}", file=sys.stderr)
            return 2
        for step in lineage(args.explain):
            inputs = ", ".join(f"({name})" for name in step.inputs) or "-"
            print(f"({step.label})  {step.rule}   from {inputs}   [{step.function}]")
            print(f"    {latex(step.result)}")
        return 0
    from checks.equations import audit
    from derive import emit

    started = time.perf_counter()
    steps = derivation()
    derived_at = time.perf_counter()
    files = emit.render([verdict.as_json() for verdict in audit()])
    print(f"derived {len(steps)} steps in {derived_at - started:.2f} s; "
          f"audited and rendered {len(files)} files in {time.perf_counter() - derived_at:.2f} s")
    target = args.out or emit.GENERATED
    if args.check:
        diff = emit.differences(files, target)
        if diff:
            sys.stdout.write(diff)
            print(f"rods derive --check: {target} is stale; run `rods derive` to update it", file=sys.stderr)
            return 1
        print(f"{target}: up to date")
        return 0
    try:
        written = emit.write(files, target)
    except OSError as error:
        print(f"rods derive: {target} is out of date and cannot be written ({error.strerror or error}: "
              f"{getattr(error, 'filename', '')})", file=sys.stderr)
        return 2
    stray = emit.strays(files, target)
    print(f"wrote {len(written)} of {len(files)} files to {target}" + ("" if written else " (all up to date)"))
    if stray:
        print(f"rods derive: {target} holds files the derivation does not produce: {', '.join(stray)}", file=sys.stderr)
    return 0


def _check(args):
    from rods.outputs import FILE

    if _refused("check", [("--json", args.json, FILE), ("--write-baseline", getattr(args, "write_baseline", None), FILE)]):
        return 2
    from checks import report

    if getattr(args, "baseline", None):  # an input too: read before the minute of checks, not after
        problem = report.read_baseline(args.baseline)[1]
        if problem:
            print(f"rods check: --baseline: {problem}", file=sys.stderr)
            return 2

    chosen = [name for name in ("equations", "solutions", "theorems", "beyond", "general") if getattr(args, name, False)]
    chosen = chosen or ["equations", "solutions", "theorems", "beyond", "general"]
    quiet = getattr(args, "quiet", False)
    sections, status, counted = {}, 0, []
    for name in chosen:
        started = time.perf_counter()
        if name == "equations":
            from checks.equations import audit

            verdicts = audit()
            if not quiet:
                print(report.equation_table(verdicts))
            rows = [v.as_json() for v in verdicts]
            bad = [row for row in rows if row["status"] == "undecided"]
        else:
            from checks.beyond import check_beyond
            from checks.general import check_general
            from checks.solutions import check_solutions
            from checks.theorems import check_theorems

            rows = {"solutions": check_solutions, "theorems": check_theorems, "beyond": check_beyond,
                    "general": check_general}[name]()
            if not quiet:
                print(report.verdict_table(rows))
            if name in ("theorems", "beyond", "general") and not quiet:
                for row in rows:
                    print(f"  {row['name']}: {row['detail']}")
            bad = [row for row in rows if row["status"] != "verified"]
        line = f"{name}: {report.counts(row['status'] for row in rows)}  ({time.perf_counter() - started:.1f} s)"
        if quiet:  # rods reproduce: the sections on one line
            counted.append(line)
        else:
            print(line + "\n")
        sections[name] = rows
        status = status or (1 if bad else 0)
    if counted:
        print("; ".join(counted))
    if args.json:
        report.write_json(args.json, sections)
        print(f"wrote {args.json}")
    if getattr(args, "write_baseline", None):
        report.write_json(args.write_baseline, report.baseline(sections))
        print(f"wrote the baseline {args.write_baseline}")
    if getattr(args, "baseline", None):
        changes = report.compare_baseline(report.baseline(sections), args.baseline)
        for change in changes:
            print(f"  changed: {change}")
        print(f"baseline {args.baseline}: " + (f"{len(changes)} verdicts changed" if changes else "no verdict changed"))
        status = max(status, 1 if changes else 0)
    return status


def _refused(command, outputs):
    """Print the first problem of the paths the command writes (rods.outputs, checked before any work); True if any."""
    from rods.outputs import first_problem

    found = first_problem(outputs)
    if found:
        print(f"rods {command}: {found}", file=sys.stderr)
    return found is not None


def _scene_outputs(files, out):
    """--out and the folder of each scene under it (named by the file's stem)."""
    from pathlib import Path

    from rods.outputs import FOLDER, SWAPPED

    return [("--out", out, FOLDER)] + [("--out", Path(out) / Path(path).stem, SWAPPED) for path in files]


def _same_stem(files):
    """The first file whose stem (its folder under --out) an earlier file of the call has, as a refusal; or None."""
    from pathlib import Path

    seen = {}
    for path in files:
        stem = Path(path).stem
        if stem in seen:
            return (f"scene {path}: has the stem {stem!r} of {seen[stem]}, given earlier in this call; both would write "
                    "one folder (rename one): nothing was run")
        seen[stem] = str(path)
    return None


def _scene(args):
    command = getattr(args, "command", "scene")
    clash = _same_stem(args.files)
    if clash:  # before any work: the first scene's minutes are not spent on a call that is refused
        print(f"rods {command}: {clash}", file=sys.stderr)
        return 3
    if not args.plan and _refused(command, _scene_outputs(args.files, args.out)):
        return 3
    current = [None]
    try:
        with _signals_as_interrupt() as received:
            return _scenes(args, command, current)
    except (KeyboardInterrupt, _Terminated) as stop:
        received = received or isinstance(stop, _Terminated)
        print(f"rods {command}: stopped by {'SIGTERM' if received else 'Ctrl-C'} at {current[0]}: nothing of it was "
              f"written under {args.out} (the folders of the scenes before it are whole)", file=sys.stderr)
        return 143 if received else 130


def _scenes(args, command, current):
    """Run every scene file of the call; `current` holds the one being run."""
    from simulate.compute import validate
    from simulate.plan import describe
    from simulate.run import run
    from simulate.scene.errors import SceneError
    from simulate.scene.schema import load

    status, stems = 0, {}
    for path in args.files:
        current[0] = path
        try:
            scene = load(path, getattr(args, "allow_files", None) or ())
            if command == "design" and scene.family != "design":
                raise SceneError(f"scene {path}: [solution] family", f"rods design runs family = \"design\" scenes; this one "
                                                                     f"is {scene.family!r} (run it with rods scene)")
            if scene.name in stems:
                raise SceneError(f"scene {path}", f"has the stem {scene.name!r} of {stems[scene.name]}, given earlier in this "
                                                  "call; both would write one folder (rename one)")
            stems[scene.name] = str(path)
            if args.plan:
                validate(scene)  # the same refusals as a run
                print(describe(scene))
                continue
            code, summary = run(scene, args.out, strict=args.strict)
        except SceneError as error:
            print(f"rods {command}: {error}", file=sys.stderr)
            status = max(status, 3)
            continue
        except OSError as error:
            print(f"rods scene: {path}: cannot write its folder under {args.out}: {error.strerror or error}", file=sys.stderr)
            status = max(status, 3)
            continue
        print(_scene_line(summary, code, args.out))
        for warning in summary["warnings"]:
            print(f"    warning: {warning}")
        status = max(status, code)
    return status


def _scene_line(summary, code, out):
    verdict = summary["verdict"]
    expected = "" if verdict == "equilibrium" else f" (expected {summary['expected']})"
    extra = ""
    if "centerline" in summary["computed"]:
        error = summary["computed"]["centerline"]["error_estimate"]
        extra = f", centerline error <= {_number(error)}{_unit(summary, 'length')}"  # a length, as the rod's
    if "equilibrium_residual_max" in summary:
        extra += f", max |residual| = {_number(summary['equilibrium_residual_max'])}{_unit(summary, 'equilibrium_residual_max')}"
    if "closure_gap" in summary:
        extra += f", closure gap {_number(summary['closure_gap'])}{_unit(summary, 'closure_gap')}"
    if "clamped_stable" in summary:
        extra += (", clamped stable" if summary["clamped_stable"] else
                  f", critical length {summary['critical_length']:.12g}{_unit(summary, 'critical_length')} "
                  f"(+- {_number(summary['critical_length_error'])}{_unit(summary, 'critical_length_error')})")
    if summary.get("closed_stable") is not None:
        index = summary["constrained_index"]
        index = f"index {index}" if index is not None else f"index at least {summary['constrained_index_at_least']}"
        extra += f", closed {'stable' if summary['closed_stable'] else 'unstable'} ({index})"
    elif "closed_stable" in summary:
        extra += ", closed stability undecided"
    if summary.get("critical_torsional_moment") is not None:
        extra += f", critical M3 {summary['critical_torsional_moment']:.10g}{_unit(summary, 'critical_torsional_moment')}"
        if "units" in summary:  # a physical ring: its excess twist at the loss of stability
            extra += f" ({summary['critical_excess_twist_turns']:.4g} turns)"
    mark = "FAILED" if code else "WARN" if summary["warnings"] else "ok"
    return f"  {mark:6s} {summary['scene']:32s} {verdict}{expected}{extra}  -> {out}/{summary['scene']}/"


def _unit(summary, key):
    """' unit' of the summary's number `key` in a scene with [units] (the summary's own units record), else ''."""
    unit = summary.get("units", {}).get(key)
    return f" {unit}" if unit else ""


def _number(value):
    """A number for a console table: always with its exponent, three significant digits."""
    return "-" if value is None else f"{value:.3g}" if value == 0 else f"{value:.2e}"


def _reproduce(args):
    from pathlib import Path

    import simulate
    from rods.outputs import FILE, FOLDER

    scenes = sorted((Path(simulate.__file__).resolve().parents[1] / "scenes").glob("*.toml"))
    studies = [path for path in scenes if "[sweep]" in path.read_text(encoding="utf-8")]
    sweeps = Path(args.out) / "sweeps"
    outputs = [*_scene_outputs(scenes, args.out), ("--out", Path(args.out) / "check.json", FILE),
               *(("--out", sweeps / path.stem, FOLDER) for path in studies)]
    if _refused("reproduce", outputs):
        return 2
    print("== rods derive --check; rods check")
    status = _derive(argparse.Namespace(explain=None, check=True, update=False, out=None))
    status = max(status, _check(argparse.Namespace(json=str(Path(args.out) / "check.json"), quiet=True)))
    print(f"== rods scene ({len(scenes)} scenes)")
    code = _scene(argparse.Namespace(files=scenes, out=args.out, plan=False, strict=True))
    status = code if code in STOPPED else max(status, code)
    if status in STOPPED:  # the scenes were stopped by a signal: so is the rest
        return status
    for path in studies:
        print(f"== rods sweep {path.name}")
        code = _sweep(argparse.Namespace(file=path, vary=[], workers=None, scheduler=None, quiet=True, out=str(sweeps),
                                         keep_points=False))
        if code in STOPPED:  # stopped by Ctrl-C or SIGTERM: not the next study
            return code
        status = max(status, min(1, code))
    print("reproduce:", "ok" if status == 0 else "FAILED")
    return status


STOPPED = (130, 143)  # the exit statuses of Ctrl-C and SIGTERM


def _max_workers():
    """--workers' bound: 4 worker processes per core (more only queue for the cores and exhaust the process table)."""
    import os

    return 4 * (os.cpu_count() or 1)


def _workers(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 1 <= value <= _max_workers():
        raise argparse.ArgumentTypeError(f"must be from 1 to {_max_workers()} (4 per core), got {value}")
    return value


def _worker_seconds(text):
    import math

    from simulate.cluster import MAX_WORKER_SECONDS

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and 0 < value <= MAX_WORKER_SECONDS):
        raise argparse.ArgumentTypeError(f"must be more than 0 and at most {MAX_WORKER_SECONDS} seconds (a day), got {text!r}")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse whose refusals are one line (its usage block buries the value that was wrong)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _progress(stream=None):
    stream = stream or sys.stdout
    terminal = stream.isatty()

    def report(done, total):
        if terminal:
            filled = int(30 * done / max(total, 1))
            stream.write(f"\r  [{'#' * filled}{'.' * (30 - filled)}] {done}/{total}")
            if done == total:
                stream.write("\n")
            stream.flush()
        elif done == total or done % max(1, total // 10) == 0:
            print(f"  {done}/{total} points", file=stream, flush=True)
    return report


def _sweep(args):
    from simulate.scene.errors import SceneError
    from simulate.sweep import Interrupted, failed, run_sweep, study

    from pathlib import Path

    from rods.outputs import FOLDER

    if _refused("sweep", [("--out", args.out, FOLDER), ("--out", Path(args.out) / Path(args.file).stem, FOLDER)]):
        return 101
    quiet = getattr(args, "quiet", False)  # rods reproduce: the closing line only
    progress = None if quiet else _progress()
    try:
        with _signals_as_interrupt() as received:
            the_study = study(args.file, args.vary, getattr(args, "allow_files", None) or ())
            if not quiet:
                print(f"sweep {the_study.name}: " + ", ".join(f"{a.name} ({len(a.values)})" for a in the_study.axes))
            table, resumed = run_sweep(the_study, args.out, args.workers, args.scheduler, args.keep_points, progress,
                                       getattr(args, "worker_wait", None), None if quiet else print)
    except SceneError as error:
        print(f"error: {error}", file=sys.stderr)
        return 101
    except (KeyboardInterrupt, _Terminated) as stop:
        received = received or isinstance(stop, _Terminated)
        how = "SIGTERM" if received else "Ctrl-C"
        kept = (f"{stop.stored} of {stop.total} points are stored under {stop.folder}; the same command resumes from them"
                if isinstance(stop, Interrupted) else "no point was run")
        print(f"rods sweep: stopped by {how}: {kept}", file=sys.stderr)
        return 143 if received else 130
    bad = [row for row in table if failed(row)]
    for row in bad[:10]:
        values = ", ".join(f"{a.name} = {row[a.name]:g}{_axis_unit(the_study, a.name)}" for a in the_study.axes)
        print(f"  {row['status']:18s} {values}: {row['message']}")
    if len(bad) > 10:
        print(f"  ... and {len(bad) - 10} more (sweep.csv has them all)")
    print(f"sweep {the_study.name}: {len(table)} points ({resumed} from an earlier run), {len(bad)} failed "
          f"-> {args.out}/{the_study.name}/sweep.csv")
    return min(len(bad), 100)


def _axis_unit(the_study, name):
    """' unit' of a swept field in a study with [units] (its numbers are in the scene's units), else ''."""
    from simulate.scene.units import field_unit, scene_units

    units = scene_units("[units]", the_study.document.get("units"))
    unit = None if units is None else field_unit(name, units)
    return f" {unit}" if unit else ""


class _Terminated(Exception):
    """SIGTERM while a folder was being written (simulate.output.files raises SystemExit(143) there)."""


@contextlib.contextmanager
def _signals_as_interrupt():
    """SIGTERM ends the block as Ctrl-C does (KeyboardInterrupt, so every cleanup runs); yields a list
    that holds the signal when SIGTERM was the cause."""
    received, raised = [], []

    def stop(signum, frame):
        if signum == signal.SIGTERM:
            received.append(signum)
        if raised:  # a second signal while the first one's cleanup runs (ending the workers) would break it off
            return
        raised.append(signum)
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, stop)
    except ValueError:  # not the main thread: signals stay as they are
        yield received
        return
    interrupt = signal.getsignal(signal.SIGINT)
    if interrupt is signal.default_int_handler:  # an ignored Ctrl-C (a background job) stays ignored
        signal.signal(signal.SIGINT, stop)
    try:
        yield received
    except SystemExit as exit:
        if exit.code != 128 + signal.SIGTERM:
            raise
        raise _Terminated from None
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, interrupt)


def _version():
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("inhomogeneous-rods")
    except PackageNotFoundError:
        return "unknown (not installed)"


def parser():
    from importlib.metadata import entry_points

    top = _Parser(prog="rods", description="Derive, check and evaluate the equilibria of Kirchhoff rods with varying bending and twisting stiffness.")
    top.add_argument("--version", action="version", version=f"rods {_version()}")
    commands = top.add_subparsers(dest="command", required=True)

    derive = commands.add_parser("derive", help="run the symbolic derivation and emit generated/")
    derive.add_argument("--explain", metavar="LABEL", help="print the chain of steps that leads to LABEL")
    mode = derive.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="compare generated/ with a fresh rendering; exit 1 with a diff if stale")
    mode.add_argument("--update", action="store_true", help="rewrite generated/ (the default)")
    derive.add_argument("--out", metavar="DIR", help="folder to write or check instead of generated/")
    derive.set_defaults(run=_derive)

    check = commands.add_parser("check", help="audit the printed equations, verify solutions and theorems")
    check.add_argument("--equations", action="store_true", help="the printed-vs-derived equation audit")
    check.add_argument("--solutions", action="store_true", help="closed-form solutions in the full equations")
    check.add_argument("--theorems", action="store_true", help="the paper's theorems, proved by computation")
    check.add_argument("--beyond", action="store_true", help="the derivations beyond the paper, each by a route of its own")
    check.add_argument("--general", action="store_true",
                       help="the paper's results re-asked under the general law (anisotropy, intrinsic curvature and twist)")
    check.add_argument("--json", metavar="FILE", help="also write the verdicts as JSON")
    check.add_argument("--quiet", action="store_true", help="print the counts only, not the tables")
    check.add_argument("--baseline", metavar="FILE", help="compare every verdict with a recorded baseline; exit 1 on any change")
    check.add_argument("--write-baseline", metavar="FILE", help="record the verdicts as a baseline")
    check.set_defaults(run=_check)

    _scene_command(commands.add_parser("scene", help="compute what scene files ask for"), "scene files (TOML)")
    _scene_command(commands.add_parser("design", help="run inverse-design scenes: the stiffness that makes a target curve an "
                                                      "equilibrium",
                                       description="The same as rods scene for scenes of family = \"design\"; writes "
                                                   "stiffness.csv (s,B,kF), the centerline and a figure of the target "
                                                   "curvature beside the designed B."), "design scene files (TOML)")

    sweep = commands.add_parser("sweep", help="run a scene over a grid of its numbers (a parameter study)",
                                description="Each point is an ordinary scene run; rows go to DIR/<stem>/sweep.csv and "
                                            "sweep.json. Points already in DIR are not run again (an interrupted sweep resumes). "
                                            "Exit status: the number of points that failed (at most 100).")
    sweep.add_argument("file", metavar="FILE", help="scene file (TOML); its [sweep] table is used when no --vary is given")
    sweep.add_argument("--vary", action="append", default=[], metavar="NAME=START:STOP:COUNT",
                       help="a [parameters] name or a dotted key (rod.length, solution.initial_curvature) over COUNT evenly "
                            "spaced values, START and STOP included (COUNT is how many values, not a step: 1:2:1 is refused, "
                            "1:2:2 is 1, 2), or NAME=v1,v2,...; several --vary make a grid")
    sweep.add_argument("--workers", type=_workers, default=None, metavar="N",
                       help=f"worker processes (default: one per core; at most 4 per core, {_max_workers()} here)")
    sweep.add_argument("--scheduler", metavar="ADDRESS", help="run the points on a dask.distributed cluster (tcp://HOST:PORT); "
                                                              "refused in one line unless it answers Dask's handshake "
                                                              "within 5 s and has a worker within --worker-wait")
    sweep.add_argument("--worker-wait", type=_worker_seconds, default=None, metavar="SECONDS",
                       help="how long --scheduler's cluster gets to have a worker, at most 86400, a day (default: 60)")
    sweep.add_argument("--out", default="out", metavar="DIR", help="output folder (default: out/)")
    sweep.add_argument("--keep-points", action="store_true", help="also write each point's tables under DIR/<stem>/point-tables/")
    _allow_files(sweep)
    sweep.set_defaults(run=_sweep)

    for command in entry_points(group="rods.commands"):  # commands of packages that stand on rods (bench)
        command.load()(commands)

    reproduce = commands.add_parser("reproduce", help="derivation check, rods check, every shipped scene and study")
    reproduce.add_argument("--out", default="out", metavar="DIR", help="output folder (default: out/)")
    reproduce.set_defaults(run=_reproduce)
    return top


def _scene_command(command, files):
    """The arguments `rods scene` and its alias `rods design` share."""
    command.add_argument("files", nargs="+", metavar="FILE", help=files)
    command.add_argument("--out", default="out", metavar="DIR", help="output folder (default: out/)")
    command.add_argument("--plan", action="store_true", help="print the plan of each scene; compute nothing")
    command.add_argument("--strict", action="store_true", help="exit 1 when a tolerance cannot be met")
    _allow_files(command)
    command.set_defaults(run=_scene)


def _allow_files(command):
    command.add_argument("--allow-files", action="append", default=[], metavar="DIR",
                         help="a folder (and below) whose files a scene may read (target_csv), besides the scene's own")


def main(argv=None):
    """Run one command; Ctrl-C or SIGTERM anywhere in it (sympy, a pool of workers) is one line, exit 130 / 143."""
    args = parser().parse_args(argv)
    received = []
    try:
        with _signals_as_interrupt() as received:
            return args.run(args)
    except (KeyboardInterrupt, _Terminated) as stop:
        terminated = bool(received) or isinstance(stop, _Terminated)
        print(f"rods {args.command}: stopped by {'SIGTERM' if terminated else 'Ctrl-C'}", file=sys.stderr)
        return 143 if terminated else 130
