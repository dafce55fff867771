"""Costs of the symbolic side: each phase in a fresh interpreter, and kernel throughput.

Throughput is points per second of one kernel on N random admissible points: the generated numpy
kernel, `sympy.lambdify` of the same expression, and the generated mpmath kernel at 15 and 50
digits (a Python loop, so it is timed on fewer points).
"""
import json
import subprocess
import sys
import time
from pathlib import Path

import mpmath
import numpy

from .timing import measure

ROOT = Path(__file__).resolve().parents[1]
KERNELS = ("residual_dif_2", "helical_tension", "initial_radius")


def phase_seconds():
    """{derive, check, emit}: seconds of each phase, run in order in one fresh interpreter."""
    output = subprocess.run([sys.executable, "-m", "bench.phases"], cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(output.stdout.strip().splitlines()[-1])


def _inputs(names, count, seed):
    rng = numpy.random.default_rng(seed)
    # positive stiffness, curvature and moment of order one; derivatives of either sign
    return {name: (rng.uniform(0.5, 2.0, count) if not name.endswith(("_d1", "_d2", "_d3")) else rng.uniform(-1, 1, count))
            for name in names}


def throughput(points=10 ** 6, mp_points=10 ** 4, kernels=KERNELS):
    """Rows of points/s for each kernel and implementation."""
    from sympy import lambdify

    from derive.kernels import kernels as derived_kernels
    from generated import mpmath_kernels, numpy_kernels

    expressions = {k.name: k for k in derived_kernels()}
    rows = []
    for name in kernels:
        kernel = expressions[name]
        names = [str(a) for a in kernel.arguments]
        values = _inputs(names, points, seed=len(rows))
        arrays = [values[n] for n in names]
        generated = getattr(numpy_kernels, name)
        lambdified = lambdify(kernel.arguments, kernel.expr, "numpy")
        for label, function in (("generated numpy", generated), ("sympy.lambdify numpy", lambdified)):
            timing = measure(lambda: function(*arrays))
            rows.append({"kernel": name, "implementation": label, "points": points,
                         "points_per_second": points / timing.seconds, "runs": timing.runs})
        reference = generated(*arrays)
        rows[-1]["max_difference_to_generated"] = float(numpy.max(numpy.abs(lambdified(*arrays) - reference)))
        scalar = getattr(mpmath_kernels, name)
        columns = [list(map(float, values[n][:mp_points])) for n in names]
        for digits in (15, 50):
            def loop(count=mp_points):
                with mpmath.workdps(digits):
                    return [scalar(*args) for args in zip(*(column[:count] for column in columns))]
            loop(100)  # warm-up
            started = time.perf_counter()
            loop()
            seconds = time.perf_counter() - started
            rows.append({"kernel": name, "implementation": f"generated mpmath, {digits} digits", "points": mp_points,
                         "points_per_second": mp_points / seconds, "runs": 1})
    return rows
