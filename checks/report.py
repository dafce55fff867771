"""Terminal tables and the JSON report of `rods check`."""
import hashlib
import json
import math

from derive.files import write_atomic


def _clip(text, width):
    text = " ".join(str(text).split())
    return text if len(text) <= width else text[: width - 3] + "..."


def table(rows, headers, widths):
    """Fixed-width text table; the last column is clipped to its width."""
    lines = ["  ".join(h.ljust(w) for h, w in zip(headers, widths)).rstrip()]
    lines.append("  ".join("-" * w for w in widths))
    for row in rows:
        lines.append("  ".join(_clip(cell, w).ljust(w) for cell, w in zip(row, widths)).rstrip())
    return "\n".join(lines)


def equation_table(verdicts):
    rows = [(v.label, v.status, v.method, v.detail) for v in verdicts]
    return table(rows, ("label", "status", "method", "detail"), (14, 13, 30, 70))


def verdict_table(verdicts):
    rows = [(v["name"], v["status"], v["method"], scientific(v["max_residual"]), v["detail"]) for v in verdicts]
    return table(rows, ("name", "status", "method", "max residual", "detail"), (38, 10, 50, 12, 40))


def scientific(value):
    """A residual for a table: with its exponent (6.16e-33), never a clipped long decimal."""
    return "-" if value is None else f"{float(value):.2e}"


def counts(statuses):
    tally = {}
    for status in statuses:
        tally[status] = tally.get(status, 0) + 1
    return ", ".join(f"{n} {status}" for status, n in tally.items())


def decade(value):
    """A residual by its decade ("1e-33"), "0" or "-": what a fingerprint may hold of a float."""
    if value is None:
        return "-"
    value = abs(float(value))
    return "0" if value == 0 else f"1e{math.floor(math.log10(value))}"


def decided(row):
    """What a judge decided on, as canonical text: its verdict, layer, steps, residual (by decade), sizes, threshold."""
    record = {key: row.get(key) for key in ("status", "method", "detail", "residuals", "threshold")}
    record["residual"] = decade(row.get("max_residual"))
    if "derived" in row:  # an equation row: the two forms it compared
        record["compared"] = [None if row[side] is None else row[side]["srepr"] for side in ("printed", "derived")]
    return json.dumps(record, sort_keys=True, ensure_ascii=True)


def fingerprint(row):
    """A stable hash of decided(row): the same on every machine, run and PYTHONHASHSEED."""
    return hashlib.sha256(decided(row).encode("utf-8")).hexdigest()[:16]


def baseline(sections):
    """section -> {row name or label: {status, fingerprint}}: what a baseline records of a report."""
    return {name: {row.get("label", row.get("name")): {"status": row["status"], "fingerprint": fingerprint(row)}
                   for row in rows} for name, rows in sections.items()}


def _recorded(entry):
    """A baseline entry; one written before fingerprints were recorded holds the status alone."""
    if isinstance(entry, dict):
        return entry.get("status", "absent"), entry.get("fingerprint")
    return entry, None


def read_baseline(path):
    """(the recorded baseline, None), or (None, why it cannot be used): read before any check runs."""
    try:
        with open(path, encoding="utf-8") as stream:
            recorded = json.load(stream)
    except (OSError, ValueError) as error:
        return None, f"the baseline {path} cannot be read ({error})"
    if not isinstance(recorded, dict):
        return None, f"the baseline {path} is not a table of sections (got {type(recorded).__name__})"
    return recorded, None


def compare_baseline(current, path):
    """Every verdict that differs from the baseline at `path`, appeared or disappeared, as a sentence.

    A verdict whose status is unchanged but whose fingerprint moved is a change too: the judge
    computed something else (fewer residuals, another threshold, a step gone) and still agreed.
    """
    recorded, problem = read_baseline(path)
    if problem:
        return [problem]
    changes = []
    for section, rows in current.items():
        before = recorded.get(section)
        if before is None:
            changes.append(f"{section}: not in the baseline")
            continue
        for name in sorted(set(before) | set(rows)):
            (old, old_print), (new, new_print) = (_recorded(table.get(name, "absent")) for table in (before, rows))
            if old != new:
                changes.append(f"{section} {name}: {old} -> {new}")
            elif old_print != new_print:
                changes.append(f"{section} {name}: still {new}, but what the judge computed changed "
                               f"(fingerprint {old_print or 'not recorded'} -> {new_print})")
    return changes


def write_json(path, report):
    write_atomic(path, json.dumps(report, indent=2, sort_keys=False) + "\n")
