"""Scene files for tests: the shipped ones, and variants written to a temporary folder."""
import tomllib
from pathlib import Path

SHIPPED = Path(__file__).resolve().parents[2] / "scenes"


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return repr(value).replace("'", '"') if '"' not in value else f"'{value}'"
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + "}"
    return repr(value)


def write_scene(folder, name, tables):
    lines = []
    for table, entries in tables.items():
        lines.append(f"[{table}]")
        lines += [f"{key} = {_toml_value(value)}" for key, value in entries.items()]
        lines.append("")
    path = Path(folder) / f"{name}.toml"
    path.write_text("\n".join(lines))
    return path


def variant(folder, shipped, name, changes):
    """A copy of a shipped scene with some keys changed (None removes a key)."""
    tables = tomllib.loads((SHIPPED / f"{shipped}.toml").read_text())
    for (table, key), value in changes.items():
        tables.setdefault(table, {})
        if value is None:
            tables[table].pop(key, None)
        else:
            tables[table][key] = value
    return write_scene(folder, name, tables)
