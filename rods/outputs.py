"""The paths a command writes, checked before any work: a refusal is one line naming the option and the path."""
import os
from pathlib import Path

FOLDER, FILE = "folder", "file"


def problem(option, path, kind=FOLDER, writable=True):
    """Why `path` (given as `option`) cannot become a `kind` (FOLDER or FILE), or None.

    A FOLDER must be one or not exist yet; a FILE must not be a folder. Either way the nearest existing
    folder above it must be a folder (a regular file cannot hold anything), and writable when `writable`
    (a command that writes only what changed, as `rods derive`, passes False)."""
    path = Path(path)
    if path.exists() or path.is_symlink():
        if kind == FOLDER and not path.is_dir():
            return f"{option} {path}: exists and is not a folder"
        if kind == FILE and path.is_dir():
            return f"{option} {path}: is a folder, not a file"
    existing = path if kind == FOLDER else path.parent
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        return f"{option} {path}: {existing} is not a folder"
    if writable and not os.access(existing, os.W_OK | os.X_OK):
        return f"{option} {path}: {existing} is not writable"
    return None


def first_problem(outputs):
    """The first problem of (option, path, kind) rows whose path is given (None skipped), or None."""
    for option, path, kind, *writable in outputs:
        found = None if path is None else problem(option, path, kind, *writable)
        if found:
            return found
    return None
