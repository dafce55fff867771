"""Metamorphic properties over every family: a change of units, the mirror image, the straight limit.

A change of units (lengths times `length`, forces times `force`; tests/simulate/units.py) leaves every
verdict (equilibrium, tolerance met, warnings) as it was and scales every number as its dimension
says; by a power of two it leaves every mesh as it was (the scene's length unit, families.length_unit). M3 -> -M3 gives the mirror image: the same curvature, the opposite torsion, a congruent curve
of the other hand. k_F(0) -> 0 meets the straight rod.
"""
import numpy
import pytest
from hypothesis import given, settings, strategies as st

import rods
from simulate.compute import validate
from tests.simulate.units import COLUMNS, CONSTANTS, ERRORS, SUMMARY, as_text, change_units, factor, mirrored, shipped
from tests.strategies import unit_factors

# one shipped scene per family (two where a family has two kinds), without figures and stability
FAMILIES = {"ring": "twisted_ring", "planar": "fig1", "planar, closed": "dna_ring", "generalized-helix": "fig2c",
            "circular-helix": "circular_helix_counterexample", "straight": "straight_twisted",
            "lancret": "lancret-nonfree", "lancret, untwisted": "lancret-untwisted", "elastica": "elastica",
            "design": "inverse-nucleosome", "design, closed": "inverse-ring-defects", "design, helix": "inverse-helix"}
# rounding-level values: their size is rounding, so they are compared by their verdicts, not digit by digit
ROUNDING = {"equilibrium_residual_max", "equilibrium_rounding_bound", "force_magnitude_spread", "residual_max",
            "closure_gap", "moment_balance_residual"}
AGREE = 1e-8  # relative, against the largest value of a table: the runs differ only in rounding
# lengths, forces and stiffnesses over the whole range (the first meshes are set in the scene's length unit)
LENGTHS, FORCES = unit_factors(), unit_factors()
POWERS = st.integers(-100, 100)  # exponents of two: 2^-100 ~ 1e-30 to 2^100 ~ 1e30


def _document(name):
    document = shipped(name)
    document["output"]["want"] = [w for w in document["output"]["want"] if w not in ("figure", "stability")]
    document["output"]["samples"] = min(document["output"].get("samples", 201), 401)
    return document


def _run(document, name="scene"):
    scene = rods.loads(as_text(document), f"{name}.toml")
    result = rods.compute(scene)
    result.scene = scene
    result.natural = _natural_sizes(result)
    return result


def _warned(summary):
    return sorted(w.split(":")[0] for w in summary["warnings"])


def _natural_sizes(result):
    """The natural size of a force, a moment and a residual on the rod: B k_F^2, B k_F, B k_F^3 with
    B and k_F at their largest (1/L where the rod is straight), so rounding-level tables have a scale."""
    fields = validate(result.scene)[1]
    bending = float(numpy.max(numpy.abs(fields.bending(result.s))))
    curvature = max(float(numpy.max(numpy.abs(fields.curvature(result.s)))), 1.0 / result.s[-1])
    return {"force": bending * curvature ** 2, "moment": bending * curvature, "residual": bending * curvature ** 3}


def _assert_scaled(base, other, length, force):
    assert other.summary["verdict"] == base.summary["verdict"]
    assert _warned(other.summary) == _warned(base.summary), (base.summary["warnings"], other.summary["warnings"])
    assert set(other.tables) == set(base.tables)
    for name, columns in COLUMNS.items():
        if name not in base.tables:
            continue
        ours = base.tables[name][1][1:]
        theirs = other.tables[name][1][1:]
        for row, (a, b, dimension) in enumerate(zip(ours, theirs, columns)):
            scaled = b / factor(dimension, length, force)
            # of the table, or of its natural size where the whole table is rounding (F = 0 on k_F = c/B)
            allowance = AGREE * max(numpy.max(numpy.abs(ours)), base.natural.get(name, 0.0))
            estimates = [run.summary["computed"].get(name, {}).get("error_estimate") for run in (base, other)]
            if name in ERRORS and None not in estimates:  # within both estimates, each in its own units
                allowance = max(allowance, estimates[0] + estimates[1] / factor(ERRORS[name], length, force))
            assert numpy.max(numpy.abs(scaled - a)) <= allowance, (name, row)
    for key, dimension in SUMMARY.items():
        if key in base.summary and key not in ROUNDING:
            natural = base.natural.get({(0, 1): "force", (1, 1): "moment", (-1, 1): "residual"}.get(dimension), 0.0)
            assert other.summary[key] / factor(dimension, length, force) == pytest.approx(
                base.summary[key], rel=AGREE, abs=AGREE * natural + 1e-300), key
    for key, value in base.summary["constants"].items():
        if key in CONSTANTS and key not in ROUNDING and key != "D":
            scaled = other.summary["constants"][key] / factor(CONSTANTS[key], length, force)
            natural = base.natural.get({(0, 1): "force", (1, 1): "moment", (-1, 1): "residual"}.get(CONSTANTS[key]), 0.0)
            assert scaled == pytest.approx(value, rel=AGREE, abs=AGREE * natural + 1e-300), key
    for key in ROUNDING & set(base.summary):  # a rounding-level value stays at the rounding level of its own units
        assert (other.summary[key] == 0) == (base.summary[key] == 0) or base.summary["verdict"] == "equilibrium", key


@pytest.mark.parametrize("family", FAMILIES)
def test_a_change_of_units_changes_no_verdict_and_scales_every_number_by_its_dimension(family):
    name = FAMILIES[family]
    base = _run(_document(name), name)

    @settings(max_examples=4)
    @given(length=LENGTHS, force=FORCES)
    def check(length, force):
        other = _run(change_units(_document(name), length, force), name)
        _assert_scaled(base, other, length, force)

    check()


def _meshes(result):
    """What each quantity was computed on: its method (which names the panels) and its evaluations."""
    return {name: (entry["method"], entry["evaluations"]) for name, entry in result.summary["computed"].items()}


@pytest.mark.parametrize("family", FAMILIES)
def test_a_change_of_units_by_a_power_of_two_keeps_every_mesh(family):
    """Lengths times 2^k (and forces times 2^j): the length unit is 2^k times as long, so every first mesh,
    feature scan and refinement is the same, panel for panel; the numbers scale as their dimensions say."""
    name = FAMILIES[family]
    base = _run(_document(name), name)

    @settings(max_examples=4)
    @given(k=POWERS, j=POWERS)
    def check(k, j):
        length, force = 2.0 ** k, 2.0 ** j
        other = _run(change_units(_document(name), length, force), name)
        assert _meshes(other) == _meshes(base)
        _assert_scaled(base, other, length, force)

    check()


def _signed_volumes(points):
    """Triple products of chords from the first point: a congruent curve keeps them, its mirror image negates them."""
    chords = points[1:] - points[0]
    picks = numpy.linspace(0, len(chords) - 3, 20).astype(int)
    return numpy.array([numpy.linalg.det(chords[[i, i + 1, i + 2]]) for i in picks]), numpy.linalg.norm(chords, axis=1)


# the Lancret family is not here: its mirror image has lambda < 0 and M3 < w < 0, which its scenes do not
# express (lambda must be positive, `inner` means 0 < w < M3), so M3 -> -M3 alone is not its mirror
MIRRORED = ["twisted_ring", "fig2c", "circular_helix_counterexample", "straight_twisted", "twisted_helix"]


@pytest.mark.parametrize("name", MIRRORED)
def test_the_mirror_image_gives_the_mirrored_answer(name):
    document = _document(name)
    base, other = _run(document, name), _run(mirrored(document), name)
    assert other.summary["verdict"] == base.summary["verdict"] and _warned(other.summary) == _warned(base.summary)
    if base.summary["verdict"] != "equilibrium":
        assert other.summary["equilibrium_residual_max"] == base.summary["equilibrium_residual_max"]
        return
    same = lambda a, b: numpy.max(numpy.abs(a - b)) <= AGREE * max(1.0, numpy.max(numpy.abs(a)))
    if "curvature" in base.tables:
        assert same(base["curvature"], other["curvature"])
    if "torsion" in base.tables:
        assert same(base["torsion"], -other["torsion"])
    if "centerline" in base.tables:
        volumes, distances = _signed_volumes(base["centerline"])
        mirror_volumes, mirror_distances = _signed_volumes(other["centerline"])
        estimate = base.summary["computed"]["centerline"]["error_estimate"]
        assert numpy.max(numpy.abs(distances - mirror_distances)) <= 4 * estimate + 1e-12 * distances.max()
        assert numpy.allclose(volumes, -mirror_volumes, rtol=1e-6, atol=1e-9 * distances.max() ** 3)
    if "force" in base.tables:  # F . n and F . t keep their values, F . b (the binormal flips) changes sign
        (n, b, t), (n2, b2, t2) = base["force"].T, other["force"].T
        assert same(n, n2) and same(b, -b2) and same(t, t2)
    if "twist-density" in base.tables:
        assert same(base["twist-density"], -other["twist-density"])
    if "residual" in base.tables:
        scale = max(1.0, numpy.max(numpy.abs(base["residual"])))
        assert numpy.max(numpy.abs(base["residual"]).max(axis=0) - numpy.abs(other["residual"]).max(axis=0)) <= 1e-12 * scale


@pytest.mark.parametrize("name, key", [("fig2c", "initial_curvature"), ("fig1", "moment_constant"), ("elastica", "initial_curvature")])
def test_a_vanishing_initial_curvature_meets_the_straight_rod(name, key):
    """As k_F(0) -> 0 the curve tends to the straight rod of the same length: its chord tends to the arc
    length and its curvature to 0, each like k_F(0) (or faster), with no jump at the limit."""
    straight = _document("straight_twisted")
    gaps, curvatures = [], []
    for k0 in (1e-3, 1e-5, 1e-7):
        document = _document(name)
        document["solution"].pop("moment_constant", None)
        document["solution"].pop("initial_curvature", None)
        document["solution"][key] = k0
        if name == "elastica":
            document["solution"]["force"] = [0.0, 0.0]
        result = _run(document, name)
        points = result["centerline"]
        chord = numpy.linalg.norm(points - points[0], axis=1)
        gaps.append(float(numpy.max(numpy.abs(chord - result.s))) / result.s[-1])
        curvatures.append(float(numpy.max(numpy.abs(result["curvature"]))))
    assert gaps[1] <= 1e-2 * gaps[0] + 1e-12 and gaps[2] <= 1e-2 * gaps[1] + 1e-12, gaps
    assert curvatures[1] <= 1.1e-2 * curvatures[0] and curvatures[2] <= 1.1e-2 * curvatures[1], curvatures
    limit = _run(straight, "straight")
    chord = numpy.linalg.norm(limit["centerline"] - limit["centerline"][0], axis=1)
    assert numpy.max(numpy.abs(chord - limit.s)) == 0.0  # the straight family is the limit, exactly
