"""Run a scene: compute its plan (simulate.compute) and write its folder as one run."""
from pathlib import Path

from .compute import compute
from .output.files import csv_text, json_text, strict as strict_json, write_folder

EXIT_OK, EXIT_TOLERANCE, EXIT_NOT_EQUILIBRIUM = 0, 1, 2


def status_of(summary, strict_tolerance=False):
    if summary["verdict"] != summary["expected"]:
        return EXIT_NOT_EQUILIBRIUM
    if strict_tolerance and summary["warnings"]:
        return EXIT_TOLERANCE
    return EXIT_OK


def summary_of(result):
    """The summary as summary.json holds it: strict JSON, a non-finite number written as null and named."""
    summary, replaced = strict_json(result.summary)
    if replaced:
        summary["warnings"].append(f"not finite, written as null: {', '.join(replaced)}")
    return summary


def files_of(result):
    """(name -> content of every file of the scene's folder, the summary)."""
    summary = summary_of(result)
    files = {f"{name}.csv": csv_text(header, columns) for name, (header, columns) in result.tables.items()}
    if result.figure is not None:
        files["figure.png"] = result.figure
    if result.stability_figure is not None:
        files["stability.png"] = result.stability_figure
    files["summary.json"] = json_text(summary)
    return files, summary


def run(scene, out_dir, strict=False):
    """Compute and write one scene into out_dir/<stem>/; returns (exit status, summary dict)."""
    result = compute(scene)
    files, summary = files_of(result)
    write_folder(Path(out_dir) / scene.name, files)
    return status_of(summary, strict), summary
