"""What `rods sweep` costs beyond the scenes it runs, and what two worker processes gain.

The study: Greenhill's scene (stability only) over 48 values of M3. Direct: the same point
documents validated and computed in a plain loop. In process: `run_sweep(workers=1)`, which adds
hashing, a row file per point (atomic), and sweep.csv/sweep.json; overhead per point = (in process
- direct) / points. Two workers: `run_sweep(workers=2)` with its pool's start-up included; the
speed-up is in process / two workers. Each folder is fresh, so nothing is resumed.
"""
import copy
import tempfile
import tomllib
from pathlib import Path

from simulate import sweep
from simulate.compute import compute
from simulate.scene.schema import from_document

from .problems import SCENES
from .user_path import side_by_side

POINTS = 48
GOAL_MS = 5.0


def _study():
    document = tomllib.loads((SCENES / "greenhill.toml").read_text())
    document["output"]["want"] = ["stability"]
    return sweep.Study("greenhill", document, [sweep.Axis("rod.torsional_moment", tuple(0.5 + 0.02 * k for k in range(POINTS)))],
                       ("stability",))


def measure(quick):
    the_study = _study()
    documents = [document for _, document in sweep.grid(the_study.document, the_study.axes, "bench")]
    repeats = 5 if quick else 9

    def direct():
        for document in documents:
            compute(from_document(copy.deepcopy(document), "greenhill.toml"))

    def swept(workers):
        def call():
            with tempfile.TemporaryDirectory() as folder:
                sweep.run_sweep(the_study, Path(folder), workers=workers)
        return call

    direct()  # warm: imports and the generated kernels
    seconds, _ = side_by_side({"direct": direct, "one": swept(1), "two": swept(2)}, repeats)
    plain, one, two = seconds["direct"], seconds["one"], seconds["two"]
    overhead_ms = 1e3 * (one - plain) / POINTS
    return {"points": POINTS, "direct_seconds": plain, "in_process_seconds": one, "two_workers_seconds": two,
            "overhead_ms_per_point": overhead_ms, "goal_ms": GOAL_MS, "goal_met": overhead_ms <= GOAL_MS,
            "speedup_two_workers": one / two}
