"""README and CI stay in step: CI runs the very test command the README gives."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _commands():
    text = (ROOT / "README.md").read_text()
    block = text.split("```sh", 1)[1].split("```", 1)[0]
    return [line.strip() for line in block.strip().splitlines()]


def test_readme_opens_with_the_main_job_and_the_test_command():
    main_job, tests = _commands()[:2]
    assert main_job.endswith("rods reproduce") and "pip install" in main_job
    assert "pytest" in tests and "pip install" in tests


def test_ci_runs_both_readme_lines_verbatim_first_each_on_a_fresh_environment():
    steps = [line for line in (ROOT / ".ci" / "run").read_text().splitlines() if line and not line.startswith("#")]
    main_job, tests = _commands()[:2]
    first_python = next(i for i, line in enumerate(steps) if "python" in line or "pip " in line or "rods " in line)
    assert steps[first_python] == main_job, "CI's first step is not the README's first line"
    assert steps.index(tests) > first_python
    for line in (main_job, tests):
        assert steps[steps.index(line) - 1] in ("rm -rf .venv", "deactivate") and "rm -rf .venv" in steps[:steps.index(line)]


def test_readme_counts_match_what_the_code_holds():
    from derive.registry import derivation, parts
    from tests.mutation.faults import FAULTS

    text = (ROOT / "README.md").read_text()
    steps = derivation()
    beyond = sum(1 for label in steps if not parts()[label][1])
    assert f"({len(steps)} steps, {beyond} of them beyond the paper)" in text
    assert f"the derivation ({len(steps)} steps)" in text
    assert f"{len(FAULTS)} plausible faults" in text and f"{len(FAULTS)} of {len(FAULTS)} caught" in text
    scenes = sorted(p.stem for p in (ROOT / "scenes").glob("*.toml"))
    assert f"the {len(scenes)} scenes" in text
    for name in scenes:
        assert f"`{name}`" in text, name


def test_every_figure_the_readme_shows_exists():
    import re

    for path in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", (ROOT / "README.md").read_text()):
        assert (ROOT / path).is_file(), path


def test_the_readme_figures_are_what_the_runs_give():
    """Every figure tests/readme_figures.py computes is in the README as it prints it; a rounding-level
    figure is printed as a bound, which the run must stay under."""
    from tests.readme_figures import BOUNDS, FIGURES

    text = (ROOT / "README.md").read_text()
    for name, figure in FIGURES:
        assert figure() in text, (name, figure())
    for name, value, bound, figure in BOUNDS:
        assert value() < bound and figure in text, (name, value(), figure)
