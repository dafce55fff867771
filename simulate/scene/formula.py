"""Scene expressions as a small exact tree, read from Python's ast without importing SymPy.

A node is a tuple: ("number", Fraction) exact, ("float", x) for a constant beyond 1e300, ("pi",),
("E",), ("s",), ("add", terms), ("mul", factors), ("pow", base, exponent) with a constant
exponent, ("apply", name, argument) and ("delta", argument, order). Constants fold exactly where
they are rational. A tree evaluates with numpy (float64, or numpy.longdouble kept), with mpmath
at the working precision, and over mpmath intervals (simulate.scene.intervals). SymPy enters only
through `to_sympy` and `from_sympy`, where a scene needs derivatives of a profile.

Allowed text: numbers, `s`, `pi`, declared parameters, + - * / **, unary minus and the functions
of FUNCTIONS. Anything else raises the scene error; the text is never executed.
"""
import ast
import functools
import math
import unicodedata
from fractions import Fraction

import numpy

from .errors import SceneError

S = ("s",)
PI, E = ("pi",), ("E",)
ZERO, ONE = ("number", Fraction(0)), ("number", Fraction(1))
FUNCTIONS = ("sin", "cos", "tan", "exp", "log", "sqrt", "sinh", "cosh", "tanh", "abs")
MAX_LENGTH = 2000
MAX_EXPONENT = 64
MAX_DEPTH = 60  # nesting of the expression's syntax tree
MAX_MAGNITUDE_DIGITS = 400  # a constant above 10^400 is refused before it is computed


def number(value):
    return ("number", Fraction(value))


def exact_number(value, where):
    """The node of a TOML number: a decimal float becomes its exact decimal (0.1 is 1/10)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(where, f"{value!r} is not a number")
    if isinstance(value, float) and not math.isfinite(value):
        raise SceneError(where, f"{value!r} is not a finite number")
    if isinstance(value, int):
        return number(value)
    return number(Fraction(repr(value))) if abs(value) < 1e300 else ("float", value)


def is_constant(node):
    kind = node[0]
    if kind == "s":
        return False
    if kind in ("add", "mul"):
        return all(is_constant(n) for n in node[1])
    if kind == "pow":
        return is_constant(node[1])
    if kind in ("apply", "delta"):
        return is_constant(node[2] if kind == "apply" else node[1])
    return True


def add(*terms):
    """Sum, with rational constants folded and nested sums flattened."""
    flat = []
    for term in terms:
        flat += term[1] if term[0] == "add" else [term]
    constant = sum((t[1] for t in flat if t[0] == "number"), Fraction(0))
    rest = [t for t in flat if t[0] != "number"]
    if constant or not rest:
        rest.append(("number", constant))
    return rest[0] if len(rest) == 1 else ("add", tuple(rest))


def total(node):
    """The node is defined for every real s (no log, root, negative or non-integer power, tan): what a zero
    factor or exponent may drop without losing where the expression is undefined."""
    kind = node[0]
    if kind in ("number", "float", "pi", "E", "s"):
        return True
    if kind in ("add", "mul"):
        return all(total(n) for n in node[1])
    if kind == "pow":
        exponent = node[2]
        return exponent[0] == "number" and exponent[1].denominator == 1 and exponent[1] >= 0 and total(node[1])
    return kind == "apply" and node[1] in ("sin", "cos", "exp", "sinh", "cosh", "tanh", "abs") and total(node[2])


def mul(*factors):
    """Product, with rational constants folded and nested products flattened; 0 absorbs the factors
    defined everywhere (`total`) and keeps the others, so that the interval proof still sees where
    0 * log(s - 100) is undefined."""
    flat = []
    for factor in factors:
        flat += factor[1] if factor[0] == "mul" else [factor]
    constant = math.prod((f[1] for f in flat if f[0] == "number"), start=Fraction(1))
    rest = [f for f in flat if f[0] != "number"]
    if constant == 0:
        rest = [f for f in rest if not total(f)]
        return ZERO if not rest else ("mul", (ZERO, *rest))
    if not rest:
        return ("number", constant)
    if constant != 1:
        rest.insert(0, ("number", constant))
    return rest[0] if len(rest) == 1 else ("mul", tuple(rest))


def power(base, exponent):
    """base ** exponent for a constant exponent; exact for a rational base and an integer exponent. A zero
    exponent drops a base defined everywhere only (log(s - 100)**0 stays, undefined where log is)."""
    if exponent == ZERO and total(base):
        return ONE
    if exponent == ONE:
        return base
    if base[0] == "number" and exponent[0] == "number" and exponent[1].denominator == 1 and not (base[1] == 0 and exponent[1] < 0):
        return ("number", base[1] ** int(exponent[1]))
    return ("pow", base, exponent)


def apply(name, argument):
    return ("apply", name, argument)


# --- the parser ------------------------------------------------------------------------------

def _magnitude(node):
    """log10 |value| of a constant node (inf where it cannot be told), without computing huge powers."""
    if node[0] == "number":
        value = node[1]
        if value == 0:
            return 0.0
        return (abs(value.numerator).bit_length() - value.denominator.bit_length()) * math.log10(2)
    import mpmath

    try:
        with mpmath.workdps(30):
            value = abs(mpmath_function(node)(mpmath.mpf(0)))
    except (ValueError, ZeroDivisionError, OverflowError, TypeError):
        return math.inf
    return float(mpmath.log10(value)) if value else 0.0


def _real(node):
    """A constant node whose value is a real number (log(-1) and sqrt(-1) are not)."""
    import mpmath

    try:
        with mpmath.workdps(30):
            return isinstance(mpmath_function(node)(mpmath.mpf(0)), mpmath.mpf)
    except (ValueError, ZeroDivisionError, OverflowError, TypeError):
        return False


def _bounded(node, where):
    if is_constant(node) and node != ZERO and abs(_magnitude(node)) > MAX_MAGNITUDE_DIGITS:
        raise SceneError(where, f"a constant overflows: beyond 10^{MAX_MAGNITUDE_DIGITS} in magnitude")
    return node


def _convert(node, parameters, where):
    if isinstance(node, ast.Expression):
        return _convert(node.body, parameters, where)
    if isinstance(node, ast.Constant):
        return exact_number(node.value, where)
    if isinstance(node, ast.Name):
        if node.id == "s":
            return S
        if node.id in parameters:
            return parameters[node.id]
        if node.id == "pi":
            return PI
        raise SceneError(where, f"unknown name {node.id!r} (use s, pi, a declared parameter or one of {', '.join(FUNCTIONS)})")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        operand = _convert(node.operand, parameters, where)
        return mul(number(-1), operand) if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)):
        left, right = _convert(node.left, parameters, where), _convert(node.right, parameters, where)
        if isinstance(node.op, ast.Add):
            return _bounded(add(left, right), where)
        if isinstance(node.op, ast.Sub):
            return _bounded(add(left, mul(number(-1), right)), where)
        if isinstance(node.op, ast.Mult):
            return _bounded(mul(left, right), where)
        if isinstance(node.op, ast.Div):
            if right == ZERO:
                raise SceneError(where, "division by zero")
            return _bounded(mul(left, power(right, number(-1))), where)
        if not (is_constant(right) and _real(right) and _magnitude(right) <= math.log10(MAX_EXPONENT) and abs(numeric_constant(right)) <= MAX_EXPONENT):
            raise SceneError(where, f"exponent {to_text(right)} is not a number of size at most {MAX_EXPONENT}")
        if is_constant(left) and left != ZERO and abs(numeric_constant(right)) * abs(_magnitude(left)) > MAX_MAGNITUDE_DIGITS:
            raise SceneError(where, f"a constant overflows: a power beyond 10^{MAX_MAGNITUDE_DIGITS}")
        if left == ZERO and numeric_constant(right) < 0:
            raise SceneError(where, "division by zero")
        return _bounded(power(left, right), where)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
        if node.keywords or len(node.args) != 1:
            raise SceneError(where, f"{node.func.id}() takes exactly one argument")
        argument = _convert(node.args[0], parameters, where)
        if node.func.id == "sqrt":
            return _bounded(power(argument, number(Fraction(1, 2))), where)
        return _bounded(apply(node.func.id, argument), where)
    raise SceneError(where, f"{type(node).__name__} is not allowed in a stiffness expression")


def _depth(tree):
    deepest, stack = 0, [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        if depth > MAX_DEPTH:
            break
        stack += [(child, depth + 1) for child in ast.iter_child_nodes(node)]
    return deepest


class _Refused(Exception):
    """A text the parser refuses, before the scene's `where` is known (parse adds it)."""


def parse(text, parameters, where):
    """The node of `text` in s; `parameters` maps names to constant nodes.

    The node depends on the text and the parameters' values only, so it is kept by them (`_parsed`):
    every scene that writes the same formula shares its tree, and so its derivatives and compiled
    evaluators (Profile), never what a scene decides with them."""
    if not isinstance(text, (str, int, float)) or isinstance(text, bool):
        raise SceneError(where, f"expected an expression in s (a string or a number), got {type(text).__name__}")
    if not isinstance(text, str):
        return exact_number(text, where)
    try:
        return _parsed(text, tuple(sorted(parameters.items())))
    except _Refused as refused:
        raise SceneError(where, str(refused)) from None
    except TypeError:  # a parameter value that is not a hashable node: parse it unkept
        return _parse_text(text, parameters, where)


@functools.lru_cache(maxsize=1024)
def _parsed(text, parameters):
    """The node of a formula's text with these (name, node) parameters; a refusal raises _Refused."""
    try:
        return _parse_text(text, dict(parameters), "")
    except SceneError as error:
        raise _Refused(error.problem) from None


def _parse_text(text, parameters, where):
    if len(text) > MAX_LENGTH:
        raise SceneError(where, f"expression longer than {MAX_LENGTH} characters")
    if not text.isascii():  # Python folds names (NFKC): a full-width s would read as s, the ligature fi as fi
        at, character = next((i, c) for i, c in enumerate(text) if not c.isascii())
        folded = unicodedata.normalize("NFKC", character)
        reads = f", which Python reads as {folded!r}" if folded != character and folded.isascii() else ""
        raise SceneError(where, f"{text!r}: the character {character!r} (U+{ord(character):04X}) at position {at + 1} is not "
                                f"ASCII{reads}; write names and numbers in ASCII")
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, ValueError) as error:
        raise SceneError(where, f"{text!r} is not an expression ({error.msg if hasattr(error, 'msg') else error})")
    except (RecursionError, MemoryError):
        raise SceneError(where, "expression nested too deeply") from None
    if _depth(tree) > MAX_DEPTH:
        raise SceneError(where, f"expression nested more than {MAX_DEPTH} levels deep")
    try:
        return _convert(tree, parameters, where)
    except (RecursionError, OverflowError, MemoryError) as error:
        raise SceneError(where, f"{text!r} cannot be evaluated ({type(error).__name__})") from None


# --- what a tree is --------------------------------------------------------------------------

def size(node):
    """Number of nodes: the work of one evaluation."""
    kind = node[0]
    if kind in ("add", "mul"):
        return 1 + sum(size(n) for n in node[1])
    if kind == "pow":
        return 1 + size(node[1]) + size(node[2])
    if kind == "apply":
        return 1 + size(node[2])
    if kind == "delta":
        return 1 + size(node[1])
    return 1


def degree(node):
    """The polynomial degree in s, or None where the node is not a polynomial."""
    if is_constant(node):
        return 0
    kind = node[0]
    if kind == "s":
        return 1
    if kind in ("add", "mul"):
        degrees = [degree(n) for n in node[1]]
        return None if None in degrees else (max(degrees) if kind == "add" else sum(degrees))
    if kind == "pow" and node[2][0] == "number" and node[2][1].denominator == 1 and node[2][1] >= 0:
        inner = degree(node[1])
        return None if inner is None else inner * int(node[2][1])
    return None


def to_text(node):
    kind = node[0]
    if kind == "number":
        return str(node[1])
    if kind == "float":
        return repr(node[1])
    if kind in ("pi", "E", "s"):
        return {"pi": "pi", "E": "E", "s": "s"}[kind]
    if kind in ("add", "mul"):
        return "(" + (" + " if kind == "add" else "*").join(to_text(n) for n in node[1]) + ")"
    if kind == "pow":
        return f"{to_text(node[1])}**{to_text(node[2])}"
    if kind == "apply":
        return f"{node[1]}({to_text(node[2])})"
    return f"delta({to_text(node[1])}, {node[2]})"


# --- derivatives ----------------------------------------------------------------------------

def _chain(name, inner):
    """d f(u) / du for f = name, as a node in u (the rules SymPy applies for a real u)."""
    if name == "sin":
        return apply("cos", inner)
    if name == "cos":
        return mul(number(-1), apply("sin", inner))
    if name == "tan":
        return add(ONE, power(apply("tan", inner), number(2)))
    if name == "exp":
        return apply("exp", inner)
    if name == "log":
        return power(inner, number(-1))
    if name == "sinh":
        return apply("cosh", inner)
    if name == "cosh":
        return apply("sinh", inner)
    if name == "tanh":
        return add(ONE, mul(number(-1), power(apply("tanh", inner), number(2))))
    if name == "abs":
        return apply("sign", inner)
    if name == "sign":
        return mul(number(2), ("delta", inner, 0))
    if name == "heaviside":
        return ("delta", inner, 0)
    raise NotATree(f"the function {name}")


def _split(term):
    """(rational coefficient, the rest as a tuple of factors) of a term."""
    factors = term[1] if term[0] == "mul" else (term,)
    if factors[0][0] == "number":
        return factors[0][1], factors[1:]
    return Fraction(1), factors


def collected_sum(terms):
    """A sum with like terms gathered (2 x + 3 x = 5 x): what keeps repeated derivatives small."""
    flat = []
    for term in terms:
        flat += term[1] if term[0] == "add" else [term]
    gathered = {}
    for term in flat:
        coefficient, rest = _split(term)
        gathered[rest] = gathered.get(rest, Fraction(0)) + coefficient
    return add(*(mul(("number", c), *rest) for rest, c in gathered.items() if c != 0)) if gathered else ZERO


def collected_product(factors):
    """A product with powers of one base gathered (u u^-2 = u^-1), for rational exponents. A derivative's
    zero factor absorbs the rest: the term is 0 wherever the profile itself is proved defined."""
    flat = []
    for factor in factors:
        flat += factor[1] if factor[0] == "mul" else [factor]
    if ZERO in flat:
        return ZERO
    exponents, order = {}, []
    for factor in flat:
        base, exponent = (factor[1], factor[2][1]) if factor[0] == "pow" and factor[2][0] == "number" else (factor, None)
        if exponent is None and factor[0] != "number":
            exponent = Fraction(1)
        if exponent is None:  # a rational constant: mul folds it
            order.append(factor)
            continue
        if base not in exponents:
            order.append(base)
            exponents[base] = Fraction(0)
        exponents[base] += exponent
    return mul(*(f if f[0] == "number" else power(f, ("number", exponents[f])) for f in order
                 if f[0] == "number" or exponents[f] != 0))


def derivative(node):
    """d node / ds as a node (sum, product, power and chain rules; constants folded, like terms and
    powers of one base gathered): a profile's derivatives without SymPy."""
    kind = node[0]
    if kind == "s":
        return ONE
    if is_constant(node):
        return ZERO
    if kind == "add":
        return collected_sum([derivative(term) for term in node[1]])
    if kind == "mul":
        factors = node[1]
        terms = []
        for i, factor in enumerate(factors):
            rate = derivative(factor)
            if rate != ZERO:
                terms.append(collected_product([*factors[:i], rate, *factors[i + 1:]]))
        return collected_sum(terms)
    if kind == "pow":
        base, exponent = node[1], node[2]
        return collected_product([exponent, power(base, add(exponent, number(-1))), derivative(base)])
    if kind == "apply":
        return collected_product([_chain(node[1], node[2]), derivative(node[2])])
    return collected_product([("delta", node[1], node[2] + 1), derivative(node[1])])  # delta(u, k)' = delta(u, k + 1) u'


# --- evaluation ------------------------------------------------------------------------------

_NUMPY = {"sin": numpy.sin, "cos": numpy.cos, "tan": numpy.tan, "exp": numpy.exp, "log": numpy.log,
          "sinh": numpy.sinh, "cosh": numpy.cosh, "tanh": numpy.tanh, "abs": numpy.abs, "sign": numpy.sign,
          "heaviside": lambda x: numpy.heaviside(x, 0.5)}


def numeric_constant(node):
    """A constant node as a float (mpmath at 30 digits where it is not rational)."""
    if node[0] == "number":
        return float(node[1])
    if node[0] == "float":
        return node[1]
    import mpmath

    with mpmath.workdps(30):
        return float(mpmath_function(node)(mpmath.mpf(0)))


def numpy_function(node, fold=True):
    """A vectorised function of s (float64 arrays, or longdouble kept) for the node; constant
    parts are evaluated once (`fold`)."""
    kind = node[0]
    if kind in ("number", "float", "pi", "E"):
        value = float(node[1]) if kind in ("number", "float") else math.pi if kind == "pi" else math.e
        return lambda s: value
    if fold and is_constant(node):
        with numpy.errstate(all="ignore"):
            value = float(numpy_function(node, fold=False)(numpy.float64(0.0)))
        return lambda s: value
    if kind == "s":
        return lambda s: s
    if kind in ("add", "mul"):
        parts = [numpy_function(n, fold) for n in node[1]]
        first, rest = parts[0], parts[1:]
        if kind == "add":
            def total(s):
                value = first(s)
                for part in rest:
                    value = value + part(s)
                return value
            return total

        def product(s):
            value = first(s)
            for part in rest:
                value = value * part(s)
            return value
        return product
    if kind == "pow":
        base, exponent = numpy_function(node[1], fold), node[2]
        if exponent == number(Fraction(1, 2)):
            return lambda s: numpy.sqrt(base(s))
        value = int(exponent[1]) if exponent[0] == "number" and exponent[1].denominator == 1 else numeric_constant(exponent)
        if isinstance(value, int) and value < 0:
            return lambda s: 1.0 / base(s) ** -value
        return lambda s: base(s) ** value
    if kind == "apply":
        function, inner = _NUMPY[node[1]], numpy_function(node[2], fold)
        return lambda s: function(inner(s))
    inner = numpy_function(node[1], fold)  # delta: 0 away from the kink, NaN at it (no kernel uses it unnoticed)
    return lambda s: numpy.where(inner(s) == 0, numpy.nan, 0.0 * inner(s))


def mpmath_function(node):
    """A function of one mpmath number, at the working precision, for the node."""
    import mpmath

    kind = node[0]
    if kind == "number":
        p, q = node[1].numerator, node[1].denominator
        return lambda s: mpmath.mpf(p) / q
    if kind == "float":
        return lambda s: mpmath.mpf(node[1])
    if kind == "pi":
        return lambda s: +mpmath.pi
    if kind == "E":
        return lambda s: +mpmath.e
    if kind == "s":
        return lambda s: s
    if kind in ("add", "mul"):
        parts = [mpmath_function(n) for n in node[1]]
        if kind == "add":
            return lambda s: mpmath.fsum(part(s) for part in parts)
        return lambda s: mpmath.fprod(part(s) for part in parts)
    if kind == "pow":
        base, exponent = mpmath_function(node[1]), node[2]
        if exponent[0] == "number" and exponent[1].denominator == 1:
            n = int(exponent[1])
            return lambda s: base(s) ** n
        if exponent == number(Fraction(1, 2)):
            return lambda s: mpmath.sqrt(base(s))
        power_of = mpmath_function(exponent)
        return lambda s: base(s) ** power_of(s)
    if kind == "apply":
        functions = {"abs": abs, "sign": mpmath.sign, "heaviside": lambda x: mpmath.mpf(1) if x > 0 else mpmath.mpf(0) if x < 0 else mpmath.mpf(0.5)}
        function = functions.get(node[1]) or getattr(mpmath, node[1])
        inner = mpmath_function(node[2])
        return lambda s: function(inner(s))
    inner = mpmath_function(node[1])
    return lambda s: mpmath.nan if inner(s) == 0 else mpmath.mpf(0)


# --- SymPy, where derivatives are needed ------------------------------------------------------

def symbol():
    from sympy import Symbol

    return Symbol("s", real=True)


def to_sympy(node):
    import sympy

    kind = node[0]
    if kind == "number":
        return sympy.Rational(node[1].numerator, node[1].denominator)
    if kind == "float":
        return sympy.Float(node[1])
    if kind == "pi":
        return sympy.pi
    if kind == "E":
        return sympy.E
    if kind == "s":
        return symbol()
    if kind == "add":
        return sympy.Add(*(to_sympy(n) for n in node[1]))
    if kind == "mul":
        return sympy.Mul(*(to_sympy(n) for n in node[1]))
    if kind == "pow":
        return sympy.Pow(to_sympy(node[1]), to_sympy(node[2]))
    if kind == "apply":
        functions = {"abs": sympy.Abs, "sign": sympy.sign, "heaviside": sympy.Heaviside}
        return (functions.get(node[1]) or getattr(sympy, node[1]))(to_sympy(node[2]))
    return sympy.DiracDelta(to_sympy(node[1]), node[2])


class NotATree(ValueError):
    """A SymPy expression with a part the tree has no node for (its text is the message)."""


def from_sympy(expr):
    """The node of a SymPy expression in s (a profile's derivative)."""
    import sympy

    if expr.is_Symbol:
        if expr.name != "s":
            raise NotATree(f"the free symbol {expr}")
        return S
    if expr.is_Rational:
        return number(Fraction(int(expr.p), int(expr.q)))
    if expr.is_Float:
        return ("float", float(expr))
    if expr == sympy.pi:
        return PI
    if expr == sympy.E:
        return E
    if expr.is_Add:
        return add(*(from_sympy(a) for a in expr.args))
    if expr.is_Mul:
        return mul(*(from_sympy(a) for a in expr.args))
    if expr.is_Pow:
        exponent = from_sympy(expr.exp)
        if not is_constant(exponent):
            raise NotATree(f"a power with exponent {expr.exp}")
        return power(from_sympy(expr.base), exponent)
    if isinstance(expr, sympy.DiracDelta):
        return ("delta", from_sympy(expr.args[0]), int(expr.args[1]) if len(expr.args) > 1 else 0)
    names = {sympy.Abs: "abs", sympy.sign: "sign", sympy.Heaviside: "heaviside", sympy.sin: "sin", sympy.cos: "cos",
             sympy.tan: "tan", sympy.exp: "exp", sympy.log: "log", sympy.sinh: "sinh", sympy.cosh: "cosh", sympy.tanh: "tanh"}
    for function, name in names.items():
        if isinstance(expr, function):
            return apply(name, from_sympy(expr.args[0]))
    raise NotATree(type(expr).__name__)
