"""Scenes for the hard cases, written next to the test, and their high-precision references."""
import numpy

from bench.problems import problem
from bench.reference import reference
from simulate.run import run
from simulate.scene.schema import load
from tests.simulate.scenes import write_scene

# min B = 2^-20 (about 1e-6), exactly representable; written without cancellation near the dip
SOFT = {"bending": "m + (1 - m)*tanh((s - 4)/w)**2", "parameters": {"m": 9.5367431640625e-07, "w": 0.015625}}


def scene(folder, name, rod, solution, output, parameters=None):
    tables = {"rod": rod, "solution": solution, "output": output}
    if parameters:
        tables["parameters"] = parameters
    return load(write_scene(folder, name, tables))


def end_point(folder, loaded):
    """Run the scene; (status, summary, x(L) as written to centerline.csv)."""
    status, summary = run(loaded, folder / "out")
    table = numpy.loadtxt(folder / "out" / loaded.name / "centerline.csv", delimiter=",", skiprows=1, ndmin=2)
    return status, summary, table[-1, 1:]


def reference_point(loaded, **options):
    exact = reference(problem(loaded), **options)
    return numpy.array([float(v) for v in exact.point]), exact.error
