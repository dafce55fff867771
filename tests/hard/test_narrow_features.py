"""Features narrower than any sampling: found by enclosures wherever they sit, or the scene refused or warned;
and the work of finding them bounded (the scene that once grew a list without end)."""
import dataclasses
import math
import subprocess
import sys
import textwrap

import mpmath
import numpy
import pytest
from hypothesis import example, given, settings

import rods
from bench.problems import SCENES, problem
from bench.reference import GUARD, graded_edges, running_points
from simulate.scene.errors import SceneError
from simulate.scene.schema import check
from tests.strategies import sub_sampling_features

OFF_GRID = math.sqrt(2) - 1  # the place moves by this fraction of the width: on no dyadic grid of the scan or the bisection


def _bump_scene(height, width, centre):
    scene = rods.load(SCENES / "fig2c.toml")
    height, width, centre = float(height), float(width), float(centre)
    return check(dataclasses.replace(scene, want=("centerline",), bending=f"1 + {height!r}*exp(-((s - {centre!r})/{width!r})**2)"))


def _reference(scene, samples, centre, width, digits=20, points=28):
    """x at the samples by composite Gauss-Legendre in mpmath (bench.reference), on the reference's own graded
    edges joined with edges graded geometrically at the known feature (from a quarter of its width)."""
    grading, h = [centre], width / 4
    while h < 8:
        grading += [centre - h, centre + h]
        h *= 1.5
    found = problem(scene)
    with mpmath.workdps(digits + GUARD):
        edges = numpy.union1d(numpy.union1d(graded_edges(found), samples), [g for g in grading if 0 < g < scene.length])
        at = dict(zip(edges, running_points(found, edges, points)))
        return numpy.array([[float(v) for v in at[s][:3]] for s in samples])


@settings(max_examples=6, deadline=None)
@given(sub_sampling_features)
@example((0.009, 5e-5, -1, 0.277))  # hid below the slope test once: estimate 1.3e-13, true error 1.5e-6
@example((0.0028, 4.5e-6, 1, 0.788))  # ... estimate 1.3e-13, true error 2.7e-8
@example((1e-4, 1e-7, 1, 0.5))  # the lowest and narrowest drawn: ... estimate 1.3e-13, true error 3e-11
def test_a_bump_or_dip_narrower_than_any_sampling_is_estimated_honestly_or_said(drawn):
    """B = 1 +- a exp(-((s - s0)/w)^2) with w down to 1e-4 u and a down to 1e-7, anywhere: the centerline's
    estimate is at least its true error (against a 20-digit reference graded at the feature), or the scene is
    refused or warned (the warning naming B and what its enclosures could not exclude)."""
    width, height, sign, place = drawn
    centre = 60.0 + 10.0 * place + OFF_GRID * width
    try:
        scene = _bump_scene(sign * height, width, centre)
        result = rods.compute(scene)
    except SceneError as refused:  # by the enclosures, naming B and the width they could not resolve
        assert "[rod] bending" in str(refused) and "B varies on a scale below" in str(refused), str(refused)
        return
    if result.summary["warnings"]:
        assert any("B is not resolved by its enclosures" in w or "tolerance" in w for w in result.summary["warnings"])
        return
    estimate = result.summary["computed"]["centerline"]["error_estimate"]
    after = numpy.flatnonzero(result.s > centre)[:3]  # the first samples past the feature, and the end
    every = numpy.r_[after, result.s.size - 1]
    error = float(numpy.abs(result["centerline"][every] - _reference(scene, result.s[every], centre, width)).max())
    assert error <= estimate, f"w = {width:g}, a = {sign * height:g} at {centre!r}: error {error:.3g} above the estimate {estimate:.3g}"


WIDTH_ZERO = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))
import dataclasses
import rods
from simulate.scene.schema import check
scene = rods.load({path!r})
scene = check(dataclasses.replace(scene, want=("centerline",), bending="1 + 0.5*exp(-((s - 61.74527816144028)/0.002)**2)"))
result = rods.compute(scene)
print(result.summary["computed"]["centerline"]["error_estimate"], len(result.summary["warnings"]))
"""
LIMIT = 3 << 30  # bytes of address space
SECONDS = 60


def test_the_scene_that_once_graded_a_width_of_zero_ends_in_bounded_memory_and_time():
    """The scan once reported a 'feature' of width 0.0 six widths from this bump, and its grading doubled h = 0
    for ever (23.7 GB before the kernel killed it): under 3 GB of address space it must end within a minute."""
    code = textwrap.dedent(WIDTH_ZERO.format(limit=LIMIT, path=str(SCENES / "fig2c.toml")))
    try:
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=SECONDS)
    except subprocess.TimeoutExpired:
        pytest.fail(f"the width-0 scene did not end within {SECONDS} s")
    if done.returncode != 0:
        out_of_memory = "MemoryError" in done.stderr or done.returncode < 0
        pytest.fail(("the width-0 scene exceeded 3 GB of address space" if out_of_memory else "the width-0 scene failed")
                    + f": {done.stderr.strip().splitlines()[-1] if done.stderr.strip() else done.returncode}")
    estimate, warnings = done.stdout.split()
    assert float(estimate) <= 1e-10 and warnings == "0"


def test_the_bump_of_the_width_zero_case_is_seen_by_the_mesh_and_estimated_honestly():
    """The same bump: the enclosures put panel edges within its width, and the estimate bounds the true error."""
    from simulate.scene.features import breakpoints

    centre, width = 61.74527816144028, 0.002
    scene = _bump_scene(0.5, width, centre)
    edges = numpy.array(breakpoints(scene.bending, scene.length))
    assert numpy.sum(numpy.abs(edges - centre) < width) >= 2
    result = rods.compute(scene)
    assert result.summary["warnings"] == []
    estimate = result.summary["computed"]["centerline"]["error_estimate"]
    every = numpy.r_[numpy.flatnonzero(result.s > centre)[:3], result.s.size - 1]
    error = float(numpy.abs(result["centerline"][every] - _reference(scene, result.s[every], centre, width)).max())
    assert error <= estimate <= 1e-10
