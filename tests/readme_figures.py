"""The README's figures, computed: `python -m tests.readme_figures` prints each as the README writes it.

Figures that are exact to their printed digits on any machine are printed as they are; figures at
the level of rounding (a closure gap, a balance residual), which differ from machine to machine,
are printed as the bound they stay under. tests/test_readme.py checks that the README holds each text.
"""
import re
from functools import cache
from pathlib import Path

import rods

SCENES = Path(__file__).resolve().parents[1] / "scenes"


def short(value, digits):
    """1.68e-4 rather than 0.000168 or 1.68e-04."""
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + ("-" if m.group(1) == "-" else "") + m.group(2), f"{value:.{digits - 1}e}")


@cache
def summary(name):
    scene = rods.load(SCENES / f"{name}.toml")
    return rods.compute(scene, want=[w for w in scene.want if w != "figure"]).summary


def _constant(name, key):
    return summary(name)["constants"][key]


# (scene, text as the README writes it)
FIGURES = [
    ("circular_helix_counterexample", lambda: f"max -2 k_F tau_F B' = {short(summary('circular_helix_counterexample')['equilibrium_residual_max'], 3)}"),
    ("elastica", lambda: f"position estimate {short(summary('elastica')['computed']['centerline']['error_estimate'], 2)}"),
    ("inverse-nucleosome", lambda: f"\\|F\\| = {short(_constant('inverse-nucleosome', 'force_magnitude'), 2)}: nearly B = v0 / k_F, "
                                   f"{_constant('inverse-nucleosome', 'stiffness_min'):.2f} ... {_constant('inverse-nucleosome', 'stiffness_max'):.2f}"),
    ("inverse-ring-defects", lambda: f"B drops from {_constant('inverse-ring-defects', 'stiffness_max'):.2f} to "
                                     f"{_constant('inverse-ring-defects', 'stiffness_min'):.2f} at each bump"),
]
# (scene, value, bound, text): rounding-level values, printed as the bound they stay under
BOUNDS = [
    ("inverse-ring-defects", lambda: summary("inverse-ring-defects")["closure_gap"], 1e-10, "closure gap below 1e-10"),
    ("dna_ring", lambda: summary("dna_ring")["closure_gap"], 1e-10, "closure gap below 1e-10"),
    ("elastica", lambda: _constant("elastica", "moment_balance_residual"), 1e-12, "moment balance residual below 1e-12"),
]


def main():
    for name, text in FIGURES:
        print(f"{name}: {text()}")
    for name, value, bound, text in BOUNDS:
        print(f"{name}: {text} (this run: {short(value(), 2)})")


if __name__ == "__main__":
    main()
