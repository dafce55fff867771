"""Targeted rewrites used by the derivation steps (no blind `simplify`)."""
from itertools import count

from sympy import Add, Derivative, Dummy, Function, Pow, collect, cos, expand, integrate, sin

from .model import s

_placeholder_ids = count()


def abbreviate(expr, units):
    """Replace each product/sum in `units` by a placeholder function of s.

    Returns the rewritten expression and a function that puts the units back, turning the
    placeholder's derivatives into unevaluated derivatives of the unit, so that (B k_F cos xi)'
    evaluates to (B k_F)' cos xi - B k_F sin xi xi', the form the paper writes.
    """
    placeholders = []
    for unit in units:
        placeholder = Function(f"unit_{next(_placeholder_ids)}", real=True)(s)
        expr = expr.subs(unit, placeholder)
        placeholders.append((placeholder, unit))

    def restore(result):
        for placeholder, unit in reversed(placeholders):
            orders = sorted(
                {dv.derivative_count for dv in result.atoms(Derivative) if dv.expr == placeholder},
                reverse=True,
            )
            for order in orders:
                result = result.subs(Derivative(placeholder, (s, order)), Derivative(unit, (s, order)))
            result = result.subs(placeholder, unit)
        return result

    restore.placeholders = [placeholder for placeholder, _ in placeholders]
    return expr, restore


def differentiate_keeping(expr, units=()):
    """Evaluate the derivatives in `expr`, keeping each of `units` as one function."""
    abbreviated, restore = abbreviate(expr, units)
    return restore(abbreviated.doit())


def collect_angle(expr, angle):
    """expr as {..} cos(angle) + {..} sin(angle) (+ the rest), each bracket collected."""
    collected = collect(expand(expr), [cos(angle), sin(angle)], evaluate=False)
    rest = Add(*[coeff * term for term, coeff in collected.items() if term not in (cos(angle), sin(angle))])
    return collected.get(cos(angle), 0) * cos(angle) + collected.get(sin(angle), 0) * sin(angle) + rest


def pythagoras(expr, angle):
    """Replace sin^2 by 1 - cos^2 of `angle` and expand, so that sin^2 + cos^2 cancels."""
    reduced = expand(expr).subs(sin(angle) ** 2, 1 - cos(angle) ** 2)
    odd = lambda e: e.is_Pow and e.base == sin(angle) and e.exp.is_Integer and e.exp > 2  # sin^3, ... (a general law)
    if any(odd(p) for p in reduced.atoms(Pow)):
        reduced = reduced.replace(odd, lambda e: sin(angle) * (1 - cos(angle) ** 2) ** ((e.exp - 1) // 2))
    return expand(reduced)


def first_integral(total_derivative):
    """X from X' (the expression whose s-derivative is `total_derivative`)."""
    return integrate(expand(total_derivative), s)


def solve_linear(expr, unknown):
    """The value of `unknown` that makes expr = 0, for expr linear in it."""
    coefficient = expand(expr).coeff(unknown)
    if coefficient == 0 or expand(expr - coefficient * unknown).has(unknown):
        raise ValueError(f"{expr} is not linear in {unknown}")
    return -(expr - coefficient * unknown) / coefficient


def exact_antiderivative(expr, function):
    """P with P' = expr, for an expression in function(s) and its derivatives that is exact.

    The highest derivative y_n must enter linearly, as g y_n; then G = int g dy_(n-1) (the lower
    derivatives held fixed) is the part of P it forces, and the rest expr - G' is treated the same
    way. An expression that is not an exact derivative raises ValueError.
    """
    f = function(s)
    total, remainder = 0, expand(expr)
    for _ in range(12):
        if remainder == 0:
            return total
        orders = [dv.derivative_count for dv in remainder.atoms(Derivative) if dv.expr == f]
        if not orders:
            raise ValueError(f"not an exact derivative: {remainder} has no derivative of {f}")
        highest = max(orders)
        levels = [Dummy(f"y{k}") for k in range(highest + 1)]
        plain = remainder
        for k in range(highest, 0, -1):
            plain = plain.subs(Derivative(f, (s, k)), levels[k])
        plain = plain.subs(f, levels[0])
        slope = expand(plain).diff(levels[highest])
        if slope.has(levels[highest]):
            raise ValueError(f"not an exact derivative: nonlinear in the derivative of order {highest}")
        part = integrate(slope, levels[highest - 1])
        for k in range(highest - 1, 0, -1):
            part = part.subs(levels[k], Derivative(f, (s, k)))
        part = part.subs(levels[0], f)
        total += part
        remainder = expand(remainder - part.diff(s))
    raise ValueError("not an exact derivative after 12 reductions")
