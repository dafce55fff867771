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


@cache
def study_point(name, index):
    """(the varied values, the row) of one point of a shipped study, as `rods sweep` computes it."""
    from simulate import sweep

    the_study = sweep.study(SCENES / f"{name}.toml")
    values, document = sweep.grid(the_study.document, the_study.axes, name)[index]
    return values, sweep.run_point(document, str(the_study.path))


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
    ("ring_inhomogeneity_sweep", lambda: f"{study_point('ring_inhomogeneity_sweep', -1)[1]['critical_torsional_moment']:.5f} "
                                         f"at a0 = {study_point('ring_inhomogeneity_sweep', -1)[0][0]:g}"),
    ("soft_spot_depth_sweep", lambda: f"{study_point('soft_spot_depth_sweep', 0)[1]['lowest_eigenvalues[0]']:.5f} "
                                      f"(the homogeneous ring)"),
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
