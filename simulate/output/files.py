"""Writing a scene's outputs: atomic files, strict JSON, and a folder that always describes one run.

A scene's folder is built aside (a hidden staging folder next to it) and swapped in whole while
the parent folder is locked, so a reader, a concurrent run or a killed run never sees a folder
mixing two runs. Staging folders of runs that died are removed by the next run that locks.
"""
import fcntl
import io
import json
import math
import os
import shutil
import signal
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy

STAGING = ".{name}.partial-{pid}-"


def write_atomic(path, payload):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = payload.encode("utf-8") if isinstance(payload, str) else payload
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def csv_text(header, columns):
    table = numpy.column_stack(columns)
    text = io.StringIO()
    numpy.savetxt(text, table, delimiter=",", header=",".join(header), comments="", fmt="%.17g")
    return text.getvalue()


def write_csv(path, header, columns):
    write_atomic(path, csv_text(header, columns))


def strict(record):
    """(copy of record with every non-finite float replaced by None, the dotted keys replaced)."""
    replaced = []

    def clean(value, key):
        if isinstance(value, float) and not math.isfinite(value):
            replaced.append(key)
            return None
        if isinstance(value, dict):
            return {k: clean(v, f"{key}.{k}" if key else str(k)) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(v, f"{key}[{i}]") for i, v in enumerate(value)]
        return value

    return clean(record, ""), replaced


def json_text(record):
    """Strict JSON (no NaN or Infinity): json.dumps refuses them rather than writing them."""
    return json.dumps(record, indent=2, allow_nan=False) + "\n"


def write_json(path, record):
    write_atomic(path, json_text(record))


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextmanager
def _locked(folder):
    descriptor = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX)
        yield
    finally:
        os.close(descriptor)  # closing releases the lock


def _remove_dead_staging(parent, name):
    for path in parent.glob(f".{name}.partial-*"):
        try:
            pid = int(path.name[len(f".{name}.partial-"):].split("-")[0])
        except ValueError:
            continue
        if pid != os.getpid() and not _alive(pid):
            shutil.rmtree(path, ignore_errors=True)


@contextmanager
def _terminate_as_exit():
    """SIGTERM raises SystemExit while a folder is staged, so the cleanup below runs."""
    def stop(signum, frame):
        raise SystemExit(128 + signum)

    try:
        previous = signal.signal(signal.SIGTERM, stop)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def write_folder(target, files):
    """Replace the folder `target` by one holding exactly `files` (name -> text or bytes), as a whole."""
    target = Path(target)
    parent = target.parent
    parent.mkdir(parents=True, exist_ok=True)
    with _terminate_as_exit():
        staging = Path(tempfile.mkdtemp(dir=parent, prefix=STAGING.format(name=target.name, pid=os.getpid())))
        retired = None
        try:
            for name, payload in files.items():
                data = payload.encode("utf-8") if isinstance(payload, str) else payload
                (staging / name).write_bytes(data)
                os.chmod(staging / name, 0o644)
            os.chmod(staging, 0o755)
            with _locked(parent):
                _remove_dead_staging(parent, target.name)
                if target.exists() or target.is_symlink():
                    if not target.is_dir() or target.is_symlink():
                        raise FileExistsError(f"{target} exists and is not a folder")
                    retired = Path(tempfile.mkdtemp(dir=parent, prefix=STAGING.format(name=target.name, pid=os.getpid())))
                    os.rename(target, retired / "old")
                os.rename(staging, target)
        finally:
            if staging.exists():
                shutil.rmtree(staging, ignore_errors=True)
            if retired is not None:
                shutil.rmtree(retired, ignore_errors=True)
