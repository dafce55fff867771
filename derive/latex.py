"""LaTeX in the paper's notation: k_F rather than k_F(s), primes for derivatives along s."""
from sympy import Derivative, Eq, MatrixBase
from sympy.core.function import AppliedUndef
from sympy.printing.latex import LatexPrinter

from .model import s


class RodLatexPrinter(LatexPrinter):
    """Functions of s print by name; (B k_F)'' prints with primes."""

    def __init__(self, settings=None):
        super().__init__({"mul_symbol": None, **(settings or {})})

    def _name(self, function):
        return self._deal_with_super_sub(function.__name__)

    def _print_Function(self, expr, exp=None):
        if isinstance(expr, AppliedUndef) and expr.args == (s,):
            name = self._name(expr.func)
            return name if exp is None else f"{name}^{{{exp}}}"
        if isinstance(expr, AppliedUndef):
            arguments = ", ".join(self._print(arg) for arg in expr.args)
            name = f"{self._name(expr.func)}({arguments})"
            return name if exp is None else f"{name}^{{{exp}}}"
        return super()._print_Function(expr, exp)

    def _print_Derivative(self, expr):
        if set(expr.variables) != {s}:
            return super()._print_Derivative(expr)
        order = expr.derivative_count
        inner = self._print(expr.expr)
        if not isinstance(expr.expr, AppliedUndef):
            inner = rf"\left({inner}\right)"
        return inner + ("'" * order if order <= 3 else f"^{{({order})}}")

    def _print_Pow(self, expr):
        if isinstance(expr.base, Derivative):
            return rf"\left({self._print(expr.base)}\right)^{{{self._print(expr.exp)}}}"
        return super()._print_Pow(expr)


def latex(obj):
    """LaTeX of an expression (read as `= 0`), an equation, or a component vector."""
    printer = RodLatexPrinter()
    if isinstance(obj, Eq):
        return f"{printer.doprint(obj.lhs)} = {printer.doprint(obj.rhs)}"
    if isinstance(obj, MatrixBase) and obj.shape[1] > 1:
        return printer.doprint(obj)
    if isinstance(obj, MatrixBase):
        return r"\begin{pmatrix}" + r" \\ ".join(printer.doprint(x) for x in obj) + r"\end{pmatrix}"
    return printer.doprint(obj)
