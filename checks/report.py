"""Terminal tables and the JSON report of `rods check`."""
import json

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


def baseline(sections):
    """section -> {row name or label: status}: what a baseline records of a report."""
    return {name: {row.get("label", row.get("name")): row["status"] for row in rows} for name, rows in sections.items()}


def compare_baseline(current, path):
    """Every verdict that differs from the baseline at `path`, appeared or disappeared, as a sentence."""
    try:
        with open(path, encoding="utf-8") as stream:
            recorded = json.load(stream)
    except (OSError, ValueError) as error:
        return [f"the baseline {path} cannot be read ({error})"]
    changes = []
    for section, rows in current.items():
        before = recorded.get(section)
        if before is None:
            changes.append(f"{section}: not in the baseline")
            continue
        for name in sorted(set(before) | set(rows)):
            old, new = before.get(name, "absent"), rows.get(name, "absent")
            if old != new:
                changes.append(f"{section} {name}: {old} -> {new}")
    return changes


def write_json(path, report):
    write_atomic(path, json.dumps(report, indent=2, sort_keys=False) + "\n")
