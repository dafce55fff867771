"""Atomic writes of the scene outputs: CSV tables, JSON and PNG."""
import io
import json
import os
import tempfile
from pathlib import Path

import numpy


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


def write_csv(path, header, columns):
    table = numpy.column_stack(columns)
    text = io.StringIO()
    numpy.savetxt(text, table, delimiter=",", header=",".join(header), comments="", fmt="%.17g")
    write_atomic(path, text.getvalue())


def write_json(path, record):
    write_atomic(path, json.dumps(record, indent=2) + "\n")
