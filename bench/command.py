"""`rods bench`: the benchmark's own sub-command, found by rods through the entry-point group
`rods.commands` (pyproject.toml), so that rods/ never imports bench/ (bench/ stands on rods/)."""
import sys
from pathlib import Path

WRITTEN = ("work_precision.csv", "work_precision.png", "user_path.png", "RESULTS.md", "summary.json")


def add_command(commands):
    """The `bench` sub-command on the `rods` parser's sub-parsers."""
    bench = commands.add_parser("bench", help="work-precision of the integrators against SciPy and mpmath; symbolic costs")
    bench.add_argument("--quick", action="store_true", help="fewer settings (under a minute); still measures the headline")
    bench.add_argument("--out", default="out/bench", metavar="DIR", help="output folder (default: out/bench/)")
    bench.add_argument("--strict", action="store_true", help="exit 1 when a warning is raised (an unmet tolerance, a weak reference)")
    bench.set_defaults(run=run)


def run(args):
    """Check the output paths before any work, then the extra's imports, then measure."""
    from rods.outputs import FILE, FOLDER, first_problem

    found = first_problem([("--out", args.out, FOLDER)] + [("--out", Path(args.out) / name, FILE) for name in WRITTEN])
    if found:
        print(f"rods bench: {found}", file=sys.stderr)
        return 2
    try:
        import matplotlib  # noqa: F401  (the figure)
        import scipy.integrate  # noqa: F401  (the baselines)

        from .run import bench
    except ImportError as error:
        print(f"rods bench: {error.name} is missing; install the bench extra: pip install -e '.[bench]'", file=sys.stderr)
        return 2
    return bench(args.out, quick=args.quick, strict=args.strict)
