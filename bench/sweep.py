"""What `rods sweep` costs beyond the scenes it runs, and a 10^4-point stability map.

The study: scenes/critical_length_sweep.toml (the critical length over eps and k_F(0); --quick: its
first two values of eps). Plain loop: the same point documents, each a new scene, validated and
computed with want = stability (what run_point computes). Sweep: `run_sweep(workers=1)` on the same
study without its figure, which adds hashing, a row file per point (atomic), sweep.csv and
sweep.json; two workers: `run_sweep(workers=2)`, its pool's start-up included. The three take turns
(bench.user_path.side_by_side); the goal is a sweep per point within GOAL x the plain loop. The
figure is drawn AFTER the timed points, from the table, and timed apart (with matplotlib imported).

The map (full bench only): 100 x 100 points over k_F(0) and the depth of a soft spot,
B = 1 - depth exp(-((s - 20) / 2)^2) on a generalized helix of length 40, stability only, run by
`run_sweep` on one worker and on two; its seconds and points per second. Each folder is fresh, so
nothing is resumed.
"""
import copy
import dataclasses
import tempfile
import time
import tomllib
from pathlib import Path

from simulate import sweep
from simulate.compute import compute
from simulate.scene.schema import from_document

from .problems import SCENES
from .user_path import round_ratio, side_by_side

GOAL = 1.2  # the sweep's seconds per point over the plain loop's, at most
MAP_SIDE = 100
SOFT_SPOT = """# a stability map: a generalized helix on a rod with a soft spot of depth `depth` at s = 20
[rod]
length = 40
bending = "1 - depth*exp(-((s - 20)/2)**2)"
twisting = "1"
torsional_moment = 0.05

[parameters]
depth = 0.5

[solution]
family = "generalized-helix"
initial_curvature = 0.24

[output]
want = ["stability"]
samples = 401
"""


def critical_length_study(quick):
    """The shipped study (its first two values of eps with --quick), without its figure."""
    the_study = sweep.study(SCENES / "critical_length_sweep.toml")
    axes = list(the_study.axes)
    if quick:
        axes[0] = dataclasses.replace(axes[0], values=axes[0].values[:2])
    return dataclasses.replace(the_study, axes=axes, want=tuple(w for w in the_study.want if w != "figure"))


def map_study(side=MAP_SIDE):
    document = tomllib.loads(SOFT_SPOT)
    axes = [sweep.Axis("solution.initial_curvature", tuple(0.1 + 0.3 * k / (side - 1) for k in range(side))),
            sweep.Axis("depth", tuple(0.9 * k / (side - 1) for k in range(side)))]
    return sweep.Study("stability-map", document, axes, ("stability",))


def _swept(the_study, workers, tables):
    def call():
        with tempfile.TemporaryDirectory() as folder:
            tables.append(sweep.run_sweep(the_study, Path(folder), workers=workers)[0])
    return call


def figure_seconds(the_study, table):
    """Seconds to draw the study's figure from its table (after the points; matplotlib imported first)."""
    from simulate.output.figures import sweep_png

    started = time.perf_counter()
    sweep_png(the_study.name, the_study.axes, table)
    return time.perf_counter() - started


def measure(quick):
    the_study = critical_length_study(quick)
    documents = [document for _, document in sweep.grid(the_study.document, the_study.axes, "bench")]
    points = len(documents)

    def direct():
        for document in documents:
            scene = from_document(copy.deepcopy(document), f"{the_study.name}.toml")
            compute(dataclasses.replace(scene, want=the_study.want))

    direct()  # warm: imports and the generated kernels
    tables = []
    calls = {"direct": direct, "one": _swept(the_study, 1, tables), "two": _swept(the_study, 2, tables)}
    seconds, rounds = side_by_side(calls, 5 if quick else 3, numbers={name: 1 for name in calls})
    ratio = round_ratio(rounds, "one", "direct")
    figure = figure_seconds(dataclasses.replace(the_study, want=the_study.want + ("figure",)), tables[-1])
    return {"study": the_study.name, "points": points, "direct_seconds": seconds["direct"],
            "in_process_seconds": seconds["one"], "two_workers_seconds": seconds["two"],
            "direct_ms_per_point": 1e3 * seconds["direct"] / points, "sweep_ms_per_point": 1e3 * seconds["one"] / points,
            "sweep_over_direct": ratio, "goal": GOAL, "goal_met": ratio <= GOAL,
            "speedup_two_workers": round_ratio(rounds, "one", "two"), "figure_seconds": figure,
            "failed_points": sum(sweep.failed(row) for row in tables[-1]), "rounds": rounds}


def stability_map(side=MAP_SIDE):
    """The side x side map on one worker and on two: seconds and points per second (each run once)."""
    the_study = map_study(side)
    found = {"points": side * side, "side": side}
    for workers in (1, 2):
        tables = []
        started = time.perf_counter()
        _swept(the_study, workers, tables)()
        seconds = time.perf_counter() - started
        found[f"workers_{workers}"] = {"seconds": seconds, "points_per_second": side * side / seconds,
                                       "failed_points": sum(sweep.failed(row) for row in tables[-1]),
                                       "critical": sum(row.get("critical_length") is not None for row in tables[-1])}
    return found
