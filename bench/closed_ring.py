"""Closed rods' stability as a new scene (issue 33): michell, dna-126bp, dna-168bp and dna_ring.

Each is `rods.compute(rods.loads(text), ["stability"])` with a new text each call (an irrelevant last digit
of the twisting stiffness, a number or a quantity with units), all timed in turns
(bench.user_path.side_by_side), so that the load drifts over all four alike. The goal: at most GOAL_SECONDS
each for michell, dna-126bp and dna_ring (dna-168bp is reported beside them).
"""
from .problems import SCENES
from .user_path import new_scene, side_by_side

GOAL_SECONDS = 0.05
SCENE_NAMES = ("michell", "dna-126bp", "dna-168bp", "dna_ring")
GOAL_SCENES = ("michell", "dna-126bp", "dna_ring")


def calls():
    """name -> a call computing that scene's stability as a new scene."""
    return {name: new_scene((SCENES / f"{name}.toml").read_text(), key="twisting", want=["stability"])
            for name in SCENE_NAMES}


def measure(quick=False):
    """{scene: {seconds, rounds, verdict, index, goal, goal_met}}: the median over the rounds of each loop."""
    timed = calls()
    first = {name: call() for name, call in timed.items()}  # warm-up, and the verdicts the timed runs repeat
    seconds, rounds = side_by_side(timed, repeats=3 if quick else 5)
    rows = {}
    for name in SCENE_NAMES:
        closed = first[name].summary
        rows[name] = {"seconds": seconds[name], "rounds": rounds[name], "closed_stable": closed.get("closed_stable"),
                      "constrained_index": closed.get("constrained_index"),
                      "goal": GOAL_SECONDS if name in GOAL_SCENES else None,
                      "goal_met": seconds[name] <= GOAL_SECONDS if name in GOAL_SCENES else None}
    return rows
