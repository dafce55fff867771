"""Differential tests of the generated kernels: numpy vs mpmath vs SymPy's evalf of the same expression.

Bound used: |numpy - reference| <= 64 eps (|f| + sum of |terms| + sum_i |x_i df/dx_i|): float64
rounding of every term plus the propagated rounding of the inputs (the condition number), with the
reference computed at 40 digits.
"""
import random
import re
import tokenize

import mpmath
import numpy
import pytest
from sympy import Add, MatrixBase, Symbol, expand

from derive.kernels import kernels
from generated import mpmath_kernels, numpy_kernels

EPS = numpy.finfo(float).eps
KERNELS = {k.name: k for k in kernels()}

POSITIVE = {"bending", "twisting", "bending_at_0", "ring_curvature", "lancret_lambda", "lancret_energy", "lancret_w_at_0"}


def _draw(name, rng, scale):
    """A valid input: stiffnesses positive, denominators bounded away from zero."""
    magnitude = rng.uniform(0.2, 3.0) * scale
    if name in POSITIVE or name.startswith("curvature") and name == "curvature":
        return magnitude
    if name in {"torsion", "curvature_at_0", "lancret_ratio", "torsional_moment", "helix_curvature", "helix_torsion",
                "lancret_w"}:
        return magnitude * rng.choice((-1, 1))
    if name == "branch_sign":
        return float(rng.choice((-1, 1)))
    return rng.uniform(-3, 3) * scale


def _inputs(kernel, rng, scale=1.0):
    values = {str(a): _draw(str(a), rng, 1.0 if str(a) == "s" else scale) for a in kernel.arguments}
    if kernel.name.startswith(("inverse_helix_lancret", "inverse_helix_energy")) and "torsion" in values:
        values["torsion"] = abs(values["torsion"])  # q = tau_F^(-1/2)
    if kernel.name == "ring_mode_threshold":  # defined for |k| >= 1
        values["mode"] = 1 + abs(values["mode"])
    if kernel.name == "lancret_half_width":  # an inner branch exists: 2 E lambda^2 M3^2 > 1 + beta^2
        values["lancret_energy"] = (1 + values["lancret_ratio"] ** 2) / (values["lancret_lambda"] * values["torsional_moment"]) ** 2
    return values


def _entries(kernel):
    """(index, expression) of each value a kernel returns: () for a scalar, (i, j) for a matrix."""
    if isinstance(kernel.expr, MatrixBase):
        return [((i, j), kernel.expr[i, j]) for i in range(kernel.expr.rows) for j in range(kernel.expr.cols)]
    return [((), kernel.expr)]


def _reference(expr, arguments, values):
    with mpmath.workdps(40):
        exact = {Symbol(k, real=True): mpmath.mpf(v) for k, v in values.items()}
        terms = list(Add.make_args(expand(expr)))
        terms += [x * expr.diff(x) for x in arguments]
        term_values = [abs(mpmath.mpf(str(t.evalf(40, subs=exact)))) for t in terms]
        value = mpmath.mpf(str(expr.evalf(40, subs=exact)))
        return value, mpmath.fsum(term_values)


@pytest.mark.parametrize("name", sorted(KERNELS))
@pytest.mark.parametrize("scale", [1.0, 1e-6, 1e3])
def test_numpy_and_mpmath_kernels_agree_with_sympy_evalf(name, scale):
    kernel, rng = KERNELS[name], random.Random(f"{name}-{scale}")
    numpy_kernel, mpmath_kernel = getattr(numpy_kernels, name), getattr(mpmath_kernels, name)
    entries = _entries(kernel)
    for _ in range(20 if len(entries) == 1 else 2):
        values = _inputs(kernel, rng, scale)
        with mpmath.workdps(40):
            high = mpmath_kernel(**{k: mpmath.mpf(v) for k, v in values.items()})
        low = numpy.asarray(numpy_kernel(**values))
        for index, expr in entries:
            reference, term_scale = _reference(expr, kernel.arguments, values)
            with mpmath.workdps(40):
                value = high[index] if index else high
                assert abs(value - reference) <= mpmath.mpf(10) ** -30 * (abs(reference) + term_scale), index
            bound = 64 * EPS * float(abs(reference) + term_scale)
            assert abs(float(low[index]) - float(reference)) <= bound, (values, index, low[index], reference)


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_numpy_kernels_are_vectorised_and_never_nan_on_valid_input(name):
    kernel, rng = KERNELS[name], random.Random(name)
    samples = [_inputs(kernel, rng) for _ in range(200)]
    arrays = {k: numpy.array([sample[k] for sample in samples]) for k in samples[0]}
    values = getattr(numpy_kernels, name)(**arrays)
    shape = kernel.expr.shape if isinstance(kernel.expr, MatrixBase) else ()
    assert values.shape == (200, *shape) and values.dtype == numpy.float64
    assert numpy.all(numpy.isfinite(values))


def test_constant_kernels_broadcast_to_the_input_shape():
    bending = numpy.linspace(1, 2, 7)
    torsion = numpy_kernels.generalized_helix_torsion(bending, 0.05)
    assert torsion.shape == (7,)
    assert numpy_kernels.axis_angle(numpy.full((2, 3), 4.8)).shape == (2, 3)


def test_every_kernel_that_divides_says_what_happens_at_zero():
    for kernel in kernels():
        _, denominator = (kernel.expr if isinstance(kernel.expr, MatrixBase) else [kernel.expr])[0].as_numer_denom()
        for index, expr in _entries(kernel):
            denominator = denominator * expr.as_numer_denom()[1]
        if denominator.free_symbols:
            assert kernel.degenerate, kernel.name
            assert kernel.degenerate in " ".join(getattr(numpy_kernels, kernel.name).__doc__.split())


def test_mpmath_kernels_hold_no_float_literal():
    with open(mpmath_kernels.__file__, "rb") as source:
        numbers = [tok.string for tok in tokenize.tokenize(source.readline) if tok.type == tokenize.NUMBER]
    assert numbers and all(re.fullmatch(r"\d+", number) for number in numbers), numbers


def test_mpmath_kernels_follow_the_callers_precision():
    with mpmath.workdps(60):
        value = mpmath_kernels.initial_radius(1, mpmath.mpf(24) / 100, mpmath.mpf(5) / 100)
        exact = mpmath.mpf(24) / 100 / ((mpmath.mpf(24) / 100) ** 2 + (mpmath.mpf(5) / 100) ** 2)
        assert abs(value - exact) < mpmath.mpf(10) ** -58


def test_kernel_tables_list_every_kernel_with_its_arguments():
    for module in (numpy_kernels, mpmath_kernels):
        assert set(module.ARGUMENTS) == set(KERNELS)
        for name, arguments in module.ARGUMENTS.items():
            assert arguments == tuple(str(a) for a in KERNELS[name].arguments)


def test_evaluation_forms_equal_the_derived_expressions():
    from sympy import cancel

    from derive.kernels import without_hypot

    rewritten = [k for k in kernels() if k.evaluation is not None]
    assert rewritten, "no kernel uses a rounding-safe evaluation form"
    for kernel in rewritten:
        assert cancel(without_hypot(kernel.evaluation) - kernel.expr) == 0, kernel.name
