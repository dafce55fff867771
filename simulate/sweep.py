"""Parameter studies: a grid of points over a scene's numbers, each point an ordinary scene run.

A point is the scene document (the TOML tables) with the varied numbers set; its key is a hash of
that document, so a folder that already holds a point's row is not recomputed (an interrupted
sweep resumes). Points run in worker processes (concurrent.futures) or on a dask.distributed
cluster; both call `run_point`, so their rows agree except for the timings.
"""
import copy
import csv
import dataclasses
import difflib
import hashlib
import io
import json
import math
import os
import time
import tomllib
from pathlib import Path

from .scene.errors import SceneError
from .scene.units import is_quantity
from .output.files import json_text, strict, write_atomic

MAX_POINTS = 100_000
TIMINGS = ("seconds",)  # columns that differ from run to run
FIXED_COLUMNS = ("status", "message", "verdict", "warnings", "seconds")


@dataclasses.dataclass(frozen=True)
class Axis:
    name: str
    values: tuple


def _numbers(where, text):
    try:
        value = float(text)
    except ValueError:
        raise SceneError(where, f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise SceneError(where, f"expected a finite number, got {text!r}")
    return value


def _range(where, start, stop, count):
    if isinstance(count, float) and count.is_integer():
        count = int(count)
    if not isinstance(count, int) or isinstance(count, bool) or not 1 <= count <= MAX_POINTS:
        raise SceneError(where, f"COUNT must be a whole number from 1 to {MAX_POINTS}, got {count!r}")
    if count == 1:
        if start != stop:  # START:STOP:1 read as a step of 1 would run START and drop STOP without a word
            raise SceneError(where, f"COUNT = 1 gives START ({start:.15g}) alone and drops STOP ({stop:.15g}); COUNT is how "
                                    f"many values, ends included ({start:.15g}:{stop:.15g}:2 gives {start:.15g}, {stop:.15g})")
        return (float(start),)
    inner = tuple(float(start) + (float(stop) - float(start)) * k / (count - 1) for k in range(count - 1))
    return inner + (float(stop),)  # STOP itself, not START + (STOP - START) rounded


def parse_vary(text):
    """One --vary: NAME=START:STOP:COUNT (COUNT evenly spaced values, ends included) or NAME=v1,v2,..."""
    where = f"--vary {text}"
    name, sep, values = text.partition("=")
    if not sep or not name.strip() or not values.strip():
        raise SceneError(where, "expected NAME=START:STOP:COUNT or NAME=v1,v2,...")
    name = name.strip()
    if ":" in values:
        parts = values.split(":")
        if len(parts) != 3:
            raise SceneError(where, "a range is START:STOP:COUNT")
        start, stop = (_numbers(where, p) for p in parts[:2])
        count = _numbers(where, parts[2])
        return Axis(name, _range(where, start, stop, int(count) if count.is_integer() else count))
    return Axis(name, tuple(_numbers(where, v) for v in values.split(",")))


def axes_of_table(table, label):
    """The [sweep] table of a scene file: name = [v1, v2, ...] or name = "START:STOP:COUNT"."""
    axes = []
    for name, value in table.items():
        where = f"{label}: [sweep] {name}"
        if isinstance(value, str):
            try:
                axes.append(parse_vary(f"{name}={value}"))
            except SceneError as error:
                raise SceneError(where, f"expected a list of numbers or \"START:STOP:COUNT\", got {value!r} "
                                        f"({error.problem})") from None
        elif isinstance(value, list) and value and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            axes.append(Axis(name, tuple(float(v) for v in value)))
        else:
            raise SceneError(where, f"expected a list of numbers or \"START:STOP:COUNT\", got {value!r}")
    return axes


def _slot(document, name, label):
    """(table, key) that NAME sets: a [parameters] entry, or a dotted key such as rod.length."""
    if "." in name:
        table, _, key = name.partition(".")
    else:
        table, key = "parameters", name
    numbers = sorted(f"{t}.{k}" if t != "parameters" else k for t, section in document.items() if isinstance(section, dict)
                     for k, v in section.items() if _variable(document, v))
    section = document.get(table)
    if not isinstance(section, dict) or key not in section:
        near = difflib.get_close_matches(name, numbers, n=1, cutoff=0.6)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise SceneError(f"{label}: --vary {name}", f"no such number in the scene{hint}; its numbers: {', '.join(numbers) or 'none'}")
    value = section[key]
    if "units" in document and is_quantity(value):  # "3 kT": the varied numbers are in the scene's [units]
        return table, key
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(f"{label}: --vary {name}", f"{table}.{key} is {value!r}, not a number")
    return table, key


def _variable(document, value):
    """A value --vary may set: a plain number, or a number with a unit ("3 kT") in a scene with [units]."""
    if isinstance(value, bool):
        return False
    return isinstance(value, (int, float)) or "units" in document and is_quantity(value)


def grid(document, axes, label):
    """Every point of the grid, in order (the last axis fastest): (values, point document)."""
    slots = [_slot(document, axis.name, label) for axis in axes]
    for k, slot in enumerate(slots):  # "a0" and "parameters.a0" are one field
        if slot in slots[:k]:
            twice = [axis.name for axis, other in zip(axes, slots) if other == slot]
            raise SceneError(label, f"{' and '.join(dict.fromkeys(twice))} vary one field ({'.'.join(slot)}) twice: "
                                    "vary it once")
    total = math.prod(len(axis.values) for axis in axes)
    if total > MAX_POINTS:
        raise SceneError(f"{label}: --vary", f"{total} points: more than {MAX_POINTS}")
    points = [((), {k: v for k, v in document.items() if k != "sweep"})]
    for axis, (table, key) in zip(axes, slots):
        grown = []
        for values, point in points:
            for value in axis.values:
                changed = copy.deepcopy(point)
                original = changed[table][key]
                changed[table][key] = int(value) if isinstance(original, int) and float(value).is_integer() else value
                grown.append((values + (value,), changed))
        points = grown
    return points


def key_of(document):
    """The hash a point is known by: its scene document, canonically serialised."""
    return hashlib.sha256(json.dumps(document, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


def _number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _scalars(summary, prefix=""):
    """Every scalar of a summary, nested tables flattened with dotted names; a list of numbers gives its
    first entry as NAME[0] (the lowest of closed rods' lowest_eigenvalues), other lists are left out."""
    found = {}
    for name, value in summary.items():
        dotted = f"{prefix}{name}"
        if isinstance(value, dict):
            found.update(_scalars(value, dotted + "."))
        elif value is None or isinstance(value, (bool, int, float, str)):
            found[dotted] = value
        elif isinstance(value, list) and value and all(_number(v) for v in value):
            found[f"{dotted}[0]"] = value[0]
    return found


def run_point(document, name, keep=None, allowed_folders=()):
    """Run one point in this process; its row (never raises for a point that fails). `name` is the
    scene file's path (absolute, so that files it names are found from any worker)."""
    from .compute import compute
    from .run import files_of, status_of, summary_of
    from .scene.schema import from_document
    from .output.files import write_folder

    started = time.perf_counter()
    try:
        scene = from_document(copy.deepcopy(document), name, allowed_folders)
        if keep is None:
            scene = _without_figure(scene)
        result = compute(scene)
        if keep is None:  # the tables are formatted only when they are kept (a 1301-row table costs about 14 ms)
            summary = summary_of(result)
        else:
            files, summary = files_of(result)
            write_folder(Path(keep) / key_of(document), files)
    except SceneError as error:
        return {"status": "refused", "message": str(error), "verdict": None, "warnings": 0,
                "seconds": round(time.perf_counter() - started, 6)}
    except (ArithmeticError, RuntimeError, ValueError) as error:  # a point that fails numerically is a row too
        return {"status": "error", "message": f"{type(error).__name__}: {error}", "verdict": None, "warnings": 0,
                "seconds": round(time.perf_counter() - started, 6)}
    code = status_of(summary, strict_tolerance=True)
    status = "ok" if code == 0 else "not-an-equilibrium" if code == 2 else "warning"
    message = summary.get("note", "") or "; ".join(summary["warnings"])
    row = {"status": status, "message": message, "verdict": summary["verdict"], "warnings": len(summary["warnings"]),
           "seconds": round(time.perf_counter() - started, 6)}
    row.update({k: v for k, v in _scalars(summary).items() if not k.startswith("computed.") and k not in row
                and k != "note" and k != "seconds"})
    return row


def _without_figure(scene):
    """A sweep draws its own figure: the points skip theirs (and stability stops at the first root)."""
    want = tuple(w for w in scene.want if w != "figure") or scene.want
    return dataclasses.replace(scene, want=want)


STATUSES = ("ok", "warning", "not-an-equilibrium", "refused", "error")


def failed(row):
    """Every row but an ok one counts as failed: a warning (a tolerance not met) too."""
    return row["status"] != "ok"


ROW_KINDS = {"status": str, "message": str, "warnings": int, "seconds": (int, float)}


def stored_row(path):
    """The row stored at `path`, or None when it is missing or damaged (then the point is run again)."""
    try:
        row = json.loads(path.read_bytes().decode("utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    return row if _whole(row) else None


def _whole(row):
    """A row as run_point writes it: the fixed columns, of their kinds, and a status it can have."""
    return (isinstance(row, dict) and "verdict" in row and row.get("status") in STATUSES
            and all(isinstance(row.get(k), kind) and not isinstance(row.get(k), bool) for k, kind in ROW_KINDS.items()))


@dataclasses.dataclass
class Study:
    name: str
    document: dict
    axes: list
    want: tuple
    path: Path = None  # the scene file, absolute
    allowed_folders: tuple = ()


def study(path, varied=(), allowed_folders=()):
    """The scene file's document and its axes: --vary strings, or its [sweep] table."""
    from .scene.schema import _read, from_document

    path = Path(path).resolve()
    allowed_folders = tuple(Path(folder).resolve() for folder in allowed_folders)
    label = f"scene {path.name}"
    try:
        document = tomllib.loads(_read(path, label))
    except tomllib.TOMLDecodeError as error:
        raise SceneError(label, f"not valid TOML ({error})") from None
    base = from_document(copy.deepcopy(document), path, allowed_folders)  # the scene itself must be valid
    if varied:
        axes = [parse_vary(text) for text in varied]
    elif isinstance(document.get("sweep"), dict) and document["sweep"]:
        axes = axes_of_table(document["sweep"], label)
    else:
        raise SceneError(f"{label}", "nothing to vary: give --vary NAME=START:STOP:COUNT or a [sweep] table")
    return Study(path.stem, document, axes, base.want, path, allowed_folders)


class Interrupted(KeyboardInterrupt):
    """A sweep stopped (Ctrl-C, SIGTERM) with `stored` of its `total` points stored in `folder`."""

    def __init__(self, stored, total, folder):
        super().__init__(f"{stored} of {total} points stored in {folder}")
        self.stored, self.total, self.folder = stored, total, folder


def _dask_rows(client, todo, arguments):
    """(key, row) of every point as the cluster finishes it; whatever is queued is cancelled however this ends."""
    from distributed import as_completed as dask_completed

    futures = {}
    try:
        futures = {client.submit(run_point, document, *arguments, pure=False): key for key, document in todo}
        for future in dask_completed(list(futures)):
            yield futures[future], future.result()
    finally:
        client.cancel(list(futures))  # nothing queued goes on running for nobody


def _local_rows(todo, workers, arguments):
    """(key, row) of every point as the worker processes finish it; on any exit (Ctrl-C, SIGTERM) the
    workers are ended at once and the queued points dropped."""
    import multiprocessing

    pool = multiprocessing.get_context("fork").Pool(workers, initializer=_warm, initargs=(os.getpid(),))
    try:
        tasks = [(key, document, arguments) for key, document in todo]
        yield from pool.imap_unordered(_keyed_point, tasks)
    finally:
        pool.terminate()
        pool.join()


def _keyed_point(task):
    key, document, arguments = task
    return key, run_point(document, *arguments)


def _warm(parent):
    """In each worker: leave Ctrl-C to the sweep, die with it (even by SIGKILL), import the toolkit once."""
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a terminal's Ctrl-C reaches the workers too: the parent decides
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the handler forked from the parent: terminate() ends a worker
    _die_with(parent)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    import simulate.compute  # noqa: F401


def _die_with(parent):
    """Linux: the kernel sends SIGKILL to this process when its parent dies (prctl PR_SET_PDEATHSIG)."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, 9)  # PR_SET_PDEATHSIG, SIGKILL
    except (OSError, AttributeError):
        pass  # elsewhere the watcher below does it
    if os.getppid() != parent:  # the parent died before the death signal was armed
        os._exit(1)


def _watch_parent(parent, seconds=0.5):
    """End this worker once its parent is gone (a worker adopted by init holds the caller's pipes)."""
    while os.getppid() == parent:
        time.sleep(seconds)
    os._exit(1)


TABLED = ("ok", "warning", "not-an-equilibrium")  # the statuses whose point has tables to keep


def run_sweep(the_study, out, workers=None, scheduler=None, keep_points=False, progress=None,
              worker_seconds=None, notice=None):
    """Run every point not already in out/<name>/points, then write sweep.csv, sweep.json (and a figure).
    Each point's row is stored as it finishes, so an interrupted sweep (KeyboardInterrupt) keeps them all.
    With keep_points, a stored point whose tables are missing is run again to write them; `notice` is told
    so, and when a scheduler has no worker yet."""
    from . import cluster

    if scheduler is not None:
        cluster.check_address(scheduler)  # an empty or malformed address, before any work
    folder = Path(out).absolute() / the_study.name  # absolute here, on the client: workers may run elsewhere
    stored = folder / "points"
    points = grid(the_study.document, the_study.axes, f"scene {the_study.name}.toml")
    keys = [key_of(document) for _, document in points]
    keep = str(folder / "point-tables") if keep_points else None
    rows = _stored_rows(stored, keys, keep, notice)
    todo = [(key, document) for key, (_, document) in zip(keys, points) if key not in rows]
    resumed = len(rows)
    path = str(the_study.path or f"{the_study.name}.toml")
    arguments = (path, keep, the_study.allowed_folders)
    done, finished, client = resumed, (), None
    try:
        if todo and scheduler is not None:  # the scheduler is probed and has a worker before the first point
            client = cluster.client_of(scheduler, worker_seconds or cluster.WORKER_SECONDS, notice=notice)
        if progress:
            progress(done, len(points))
        if todo and workers == 1 and client is None:
            finished = ((key, run_point(document, *arguments)) for key, document in todo)
        elif client is not None:
            finished = _dask_rows(client, todo, arguments)
        elif todo:
            finished = _local_rows(todo, workers or os.cpu_count() or 1, arguments)
        for key, row in finished:
            rows[key] = _store(stored, key, row)
            done += 1
            if progress:
                progress(done, len(points))
    except KeyboardInterrupt:
        kept = sum((stored / f"{key}.json").is_file() for key in keys)
        raise Interrupted(kept, len(points), stored) from None
    finally:
        if hasattr(finished, "close"):
            finished.close()  # ends the workers (or cancels the cluster's queue) now, not when collected
        if client is not None:
            client.close()
    table = []
    for (values, _), key in zip(points, keys):
        row = {axis.name: value for axis, value in zip(the_study.axes, values)}
        row["point"] = key
        row.update(rows[key])
        table.append(row)
    _write(folder, the_study, table, resumed)
    return table, resumed


def _stored_rows(stored, keys, keep, notice):
    """The rows already stored, by key; a damaged one is left out (run again), and so is, when tables are
    kept, a point that has none although its status gives it tables (a sweep first run without --keep-points)."""
    rows, untabled = {}, 0
    for key in keys:
        row = stored_row(stored / f"{key}.json")
        if row is not None and keep is not None and row["status"] in TABLED and \
                not (Path(keep) / key / "summary.json").is_file():
            untabled += 1
            continue
        if row is not None:
            rows[key] = row
    if untabled and notice:
        many = untabled > 1
        notice(f"--keep-points: {untabled} stored point{'s' if many else ''} {'have' if many else 'has'} no tables under "
               f"{keep}; {'they are' if many else 'it is'} run again to write them")
    return rows


def _store(stored, key, row):
    write_atomic(stored / f"{key}.json", json_text(strict(row)[0]))
    return row


def columns_of(the_study, table):
    names = [axis.name for axis in the_study.axes] + ["point", *FIXED_COLUMNS]
    rest = sorted({k for row in table for k in row} - set(names))
    return names + rest


def csv_of(the_study, table):
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    columns = columns_of(the_study, table)
    writer.writerow(columns)
    for row in table:
        writer.writerow(["" if row.get(c) is None else repr(row[c]) if isinstance(row[c], float) else row[c] for c in columns])
    return text.getvalue()


def _write(folder, the_study, table, resumed):
    record = {"scene": the_study.name, "axes": {a.name: list(a.values) for a in the_study.axes},
              "points": len(table), "failed": sum(failed(r) for r in table), "resumed": resumed, "rows": table}
    write_atomic(folder / "sweep.csv", csv_of(the_study, table))
    write_atomic(folder / "sweep.json", json_text(strict(record)[0]))
    if "figure" in the_study.want and len(the_study.axes) <= 2:  # lines over one name, heat maps over two
        from .output.figures import sweep_png

        write_atomic(folder / "sweep.png", sweep_png(the_study.name, the_study.axes, table))
