"""Inverse design of scenes/inverse-nucleosome.toml as a new scene, against its forward centerline.

The design (the stiffness closest to uniform that makes the target curvature an equilibrium) is
`rods.compute(rods.loads(text))` with a new text each call (an irrelevant last digit of the
parameter `mean`), asking for the scene's quantities but the figure. Its forward centerline is the
same curve computed forward: the planar family with B = 1 / k_target and moment constant 1
(k_F = c / B is the target), a new text each call, centerline only. Both are timed in turns
(bench.user_path.side_by_side); the goal is a design at most GOAL times the forward centerline.
The scene with its figure is timed beside them (a labelled row: where the rest of the time goes).
"""
import re

from .problems import SCENES
from .user_path import new_scene, round_ratio, side_by_side

GOAL = 20.0
FORWARD = """# the forward centerline of inverse-nucleosome: k_F = c / B = mean + swing cos(2 pi s / repeat)
[rod]
length = 63
bending = "1/(0.3 + 0.1*cos(2*pi*s/10.5))"
torsional_moment = 0

[solution]
family = "planar"
moment_constant = 1.0

[output]
want = ["centerline"]
samples = 1261
tolerance = 1e-10
"""


def texts():
    """(the design without its figure, the design as shipped, the forward centerline)."""
    shipped = (SCENES / "inverse-nucleosome.toml").read_text()
    want = re.search(r'(?m)^want = \[(.*)\]$', shipped)
    if want is None:
        raise ValueError("inverse-nucleosome.toml has no `want = [...]` line")
    kept = ", ".join(w for w in (x.strip() for x in want.group(1).split(",")) if w != '"figure"')
    return shipped.replace(want.group(0), f"want = [{kept}]"), shipped, FORWARD


def measure(quick):
    design, shipped, forward = texts()
    calls = {"design": new_scene(design, key="mean"), "forward": new_scene(forward, key="moment_constant"),
             "with_figure": new_scene(shipped, key="mean")}
    for call in calls.values():
        call()  # imports (matplotlib for the figure) before the rounds
    seconds, rounds = side_by_side(calls, repeats=3 if quick else 5)
    ratio = round_ratio(rounds, "design", "forward")
    return {"design_seconds": seconds["design"], "forward_seconds": seconds["forward"],
            "with_figure_seconds": seconds["with_figure"], "ratio": ratio,
            "figure_over_design": round_ratio(rounds, "with_figure", "design"),
            "goal": GOAL, "goal_met": ratio <= GOAL, "rounds": rounds}
