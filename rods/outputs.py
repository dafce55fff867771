"""The paths a command writes, checked before any work: a refusal is one line naming the option and the path."""
import os
from pathlib import Path

FOLDER, FILE, SWAPPED = "folder", "file", "swapped"  # SWAPPED: a scene's folder, replaced whole (simulate.output.files)


def problem(option, path, kind=FOLDER, writable=True):
    """Why `path` (given as `option`) cannot become a `kind` (FOLDER, FILE or SWAPPED), or None.

    A FOLDER must be one or not exist yet; a SWAPPED folder too, and not a symbolic link (the link would be
    replaced, not followed); a FILE must not be a folder. Either way the nearest existing
    folder above it must be a folder (a regular file cannot hold anything), and writable when `writable`
    (a command that writes only what changed, as `rods derive`, passes False)."""
    path = Path(path)
    if path.exists() or path.is_symlink():
        if kind == SWAPPED and path.is_symlink():
            return f"{option} {path}: is a symbolic link; a scene's folder is replaced whole, not written through a link"
        if kind != FILE and not path.is_dir():
            return f"{option} {path}: exists and is not a folder"
        if kind == FILE and path.is_dir():
            return f"{option} {path}: is a folder, not a file"
    existing = path.parent if kind == FILE else path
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
