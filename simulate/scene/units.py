"""Physical units in scene files (pint, a core dependency, imported only by a scene with units).

A `[units]` table picks the scene's length and energy units (`length = "nm"`, `energy = "kT"`); a
field may then be a string "<magnitude> <unit>" ("126 bp", "50 kT nm", "3 kT", "1/126 turn/bp") or
a persistence length "<magnitude> <length unit> persistence" (a stiffness B = Lp kT). Each such
field is checked against its dimension and converted to a plain number in the scene's units, so
the computation (scale-free) never sees a unit. Numbers without a unit, formulas in s and
[parameters] are in the scene's units already.

The magnitude is split off here and read as a decimal number (or a ratio p/q of two); only the unit
part reaches pint, and only when it matches a whitelist grammar: names, `*`, `/`, spaces and
integer powers (`^2`, `**-1`), after µ/μ (micro) and Å (angstrom) are written as ASCII names.
pint's unit parser tokenises and evaluates its own tree (no Python eval since pint 0.7); the grammar
keeps anything else from reaching it at all.

Scenes without units never import pint.
"""
import logging
import math
import re
from fractions import Fraction
from functools import lru_cache

from .errors import SceneError

INSTALL = "pip install -e ."  # pint is a core dependency: an environment without it was installed by hand
TEMPERATURE = 298.15  # kelvin: kT = k_B * 298.15 K (25 C) is the thermal energy unit
DEFINITIONS = (
    "base_pair = 0.34 * nanometer = bp",  # the rise of B-DNA per base pair (not pint's basis point)
    f"kT = {TEMPERATURE} * boltzmann_constant * kelvin",  # before any parse: 'kT' is not the kilotesla
)

# the dimension of each field that may carry a unit: (power of length, power of energy)
LENGTH, STIFFNESS, MOMENT, CURVATURE, FORCE = (1, 0), (1, 1), (0, 1), (-1, 0), (-1, 1)
ROD_FIELDS = {"length": LENGTH, "bending": STIFFNESS, "twisting": STIFFNESS, "torsional_moment": MOMENT}
SOLUTION_FIELDS = {"curvature": CURVATURE, "initial_curvature": CURVATURE, "torsion": CURVATURE,
                   "a0": STIFFNESS, "b0": STIFFNESS,  # (ring): B = a0 cos Ks + b0 sin Ks + c0 / K^2
                   "c0": FORCE,  # B K^2: an energy per length
                   "moment_constant": MOMENT, "tension": FORCE}
OUTPUT_FIELDS = {"tolerance": LENGTH}  # the centerline's absolute error: a length
DIMENSION_NAMES = {LENGTH: "a length (e.g. nm, bp)",
                   STIFFNESS: "an energy x length (a stiffness: e.g. kT nm, pN nm^2, or '50 nm persistence')",
                   MOMENT: "an energy (a moment: e.g. kT, pN nm)",
                   CURVATURE: "an inverse length (a curvature: e.g. 1/nm, turn/bp)",
                   FORCE: "an energy / length (e.g. kT/nm, pN)"}

NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
FACTOR = r"(?:[A-Za-z_]+|1)(?:\s*(?:\^|\*\*)\s*[+-]?\d+)?"
UNIT = re.compile(rf"{FACTOR}(?:(?:\s*[*/]\s*|\s+){FACTOR})*")
QUANTITY = re.compile(rf"\s*(?P<magnitude>{NUMBER}(?:/{NUMBER})?)(?:\s+|\s*(?=/))(?P<unit>.*?)"
                      rf"(?:\s+(?P<persistence>persistence))?\s*")  # "0.05 / nm" and "0.05/nm": per nm


GRAMMAR = "unit names (nm, bp, kT, pN, µm, Å) joined by spaces, * and /, with integer powers (^2, **-1); no parentheses"
SPELLINGS = {"\u00b5": "micro", "\u03bc": "micro",  # the micro sign and the Greek mu: the micro prefix
             "\u00c5": "angstrom", "\u212b": "angstrom"}  # the letter A with ring and the angstrom sign


def ascii_unit(text):
    """`text` with the non-ASCII unit spellings µ, μ (micro) and Å (angstrom) written in ASCII names,
    before the whitelist grammar reads it."""
    for spelling, name in SPELLINGS.items():
        text = text.replace(spelling, name)
    return text


def split(text):
    """(magnitude text, unit text, persistence?) of "<magnitude> <unit> [persistence]", or None."""
    if not isinstance(text, str):
        return None
    match = QUANTITY.fullmatch(text)
    if match is None:
        return None
    unit = ascii_unit(match["unit"])
    unit = f"1 {unit}" if unit.startswith("/") else unit  # a reciprocal unit: "/ nm" is "1 / nm"
    if not UNIT.fullmatch(unit):
        return None
    return match["magnitude"], unit, match["persistence"] is not None


def unit_outside_grammar(text):
    """The unit part of a string that starts with a number but whose unit the grammar does not read
    ("1 turn/(126 bp)", "0.15 nm^(-1)"), or None."""
    if not isinstance(text, str) or is_quantity(text):
        return None
    match = QUANTITY.fullmatch(text)
    return None if match is None else text[match.start("unit"):].strip()


def is_quantity(value):
    """The value is a string that reads as a number with a unit (needs pint and a [units] table)."""
    return split(value) is not None


@lru_cache(maxsize=1)
def _pint_registry():
    import pint  # a core dependency; ImportError only where it was removed by hand

    registry = pint.UnitRegistry()
    quiet = logging.getLogger("pint.util")  # bp is pint's basis point: redefined here, on purpose
    level = quiet.level
    quiet.setLevel(logging.ERROR)
    try:
        for definition in DEFINITIONS:
            registry.define(definition)
    finally:
        quiet.setLevel(level)
    return registry


def registry(where):
    """This toolkit's own pint UnitRegistry (bp and kT defined on it, not on pint's global one)."""
    try:
        return _pint_registry()
    except ImportError:
        raise SceneError(where, f"physical units need pint (a core dependency), which is not installed here: {INSTALL}") from None


def unit_of(where, text, shown=None):
    """The pint unit that `text` names (the whitelist grammar first); SceneError naming it (or the value
    `shown` it came from) otherwise."""
    shown = text if shown is None else shown
    ureg = registry(where)
    import pint

    if not isinstance(text, str) or not UNIT.fullmatch(ascii_unit(text.strip())):
        raise SceneError(where, f"{shown!r} is not a unit ({GRAMMAR})")
    try:
        return ureg.parse_units(ascii_unit(text.strip()))
    except pint.UndefinedUnitError as error:
        raise SceneError(where, f"{shown!r}: unknown unit ({error})") from None
    except (pint.PintError, ValueError, TypeError) as error:
        raise SceneError(where, f"{shown!r} is not a unit ({error})") from None


def scene_units(where, given):
    """The [units] table as (length unit, energy unit) texts, each checked for its dimension; None: no units."""
    if given is None:
        return None
    if isinstance(given, dict):
        unknown = set(given) - {"length", "energy"}
        if unknown:
            raise SceneError(f"{where} {sorted(unknown)[0]}", "unknown key; [units] takes length and energy")
        missing = [key for key in ("length", "energy") if key not in given]
        if missing:
            raise SceneError(where, f"missing key {missing[0]!r}: [units] takes both length (e.g. \"nm\") and "
                                    "energy (e.g. \"kT\")")
        given = (given["length"], given["energy"])
    if not isinstance(given, tuple) or len(given) != 2:
        raise SceneError(where, f"expected a table with keys length and energy, got {given!r}")
    length, energy = given
    _dimension(f"{where} length", length, unit_of(f"{where} length", length), LENGTH, registry(where))
    _dimension(f"{where} energy", energy, unit_of(f"{where} energy", energy), MOMENT, registry(where))
    return length.strip(), energy.strip()


def _target(units, dimension):
    ureg = registry("[units]")
    length, energy = (ureg.parse_units(ascii_unit(text)) for text in units)
    return length ** dimension[0] * energy ** dimension[1]


def _dimension(where, text, unit, dimension, ureg):
    expected = {LENGTH: ureg.meter, MOMENT: ureg.joule}.get(dimension)
    if expected is None or unit.dimensionality != expected.dimensionality:
        raise SceneError(where, f"{text!r} is not {DIMENSION_NAMES[dimension]}")


def convert(where, text, dimension, units):
    """The number `text` ("<magnitude> <unit>" or "<magnitude> <length> persistence") stands for in the
    scene's units, after checking that it is of `dimension`."""
    magnitude, unit_text, persistence = split(text)
    if units is None:
        raise SceneError(where, f"{text!r} has a unit, so the scene needs a [units] table choosing its length and "
                                "energy units (e.g. length = \"nm\", energy = \"kT\")")
    ureg = registry(where)
    unit = unit_of(where, unit_text, text)
    quantity = _magnitude(where, text, magnitude) * unit
    if persistence:
        if dimension != STIFFNESS:
            raise SceneError(where, f"{text!r}: a persistence length gives a stiffness (B = Lp kT); "
                                    f"this field is {DIMENSION_NAMES[dimension]}")
        if unit.dimensionality != ureg.meter.dimensionality:
            raise SceneError(where, f"{text!r}: a persistence length must be a length (e.g. nm)")
        quantity = quantity * ureg.kT
    target = _target(units, dimension)
    if quantity.dimensionality != target.dimensionality:
        raise SceneError(where, f"{text!r} is {_dimensionality(quantity)}; expected {DIMENSION_NAMES[dimension]}")
    try:
        number = float(quantity.to(target).magnitude)
    except (OverflowError, ZeroDivisionError):
        number = math.inf
    if not math.isfinite(number):
        raise SceneError(where, f"{text!r} is not a finite number in the scene's units ({_unit_names(units)})")
    if number == 0 and quantity.magnitude != 0:
        raise SceneError(where, f"{text!r} is too small for a floating-point number in the scene's units "
                                f"({_unit_names(units)}): it would silently become 0")
    return number


def _magnitude(where, text, magnitude):
    """The float that the magnitude "<number>" or "<number>/<number>" of `text` stands for, read exactly
    (a Fraction) first: SceneError for a division by zero, an overflow to inf and an underflow to 0."""
    numerator, _, denominator = magnitude.partition("/")
    if denominator and Fraction(denominator) == 0:
        raise SceneError(where, f"{text!r}: division by zero in the magnitude")
    value = Fraction(numerator) / Fraction(denominator) if denominator else Fraction(numerator)
    try:
        number = float(value)
    except OverflowError:
        raise SceneError(where, f"{text!r}: the magnitude is not a finite floating-point number "
                                "(beyond 1.8e308)") from None
    if number == 0 and value != 0:
        raise SceneError(where, f"{text!r}: the magnitude is too small for a floating-point number "
                                "(below 5e-324): it would silently become 0")
    return number


def _unit_names(units):
    return f"length in {units[0]}, energy in {units[1]}"


def _dimensionality(quantity):
    for dimension, name in DIMENSION_NAMES.items():
        if quantity.dimensionality == _target(("m", "J"), dimension).dimensionality:
            return name.split(" (")[0]
    return f"of dimension {quantity.dimensionality}" if quantity.dimensionality else "dimensionless"


def unit_names(units):
    """dimension -> the name of its unit in the scene's (length, energy) units: nm, kT nm, kT / nm, ..."""
    length, energy = units
    return {LENGTH: length, MOMENT: energy, STIFFNESS: f"{energy} {length}", FORCE: f"{energy} / {length}",
            CURVATURE: f"1 / {length}", RESIDUAL: f"{energy} / {length}^2"}


def field_unit(dotted, units):
    """The unit of the scene field `table.key` ("rod.length") in the scene's units, or None where the field
    has no dimension of its own (a [parameters] name)."""
    table, _, key = dotted.partition(".")
    fields = {"rod": ROD_FIELDS, "solution": SOLUTION_FIELDS, "output": OUTPUT_FIELDS}.get(table, {})
    return unit_names(units)[fields[key]] if key in fields else None


def reported(units, summary):
    """Which unit each quantity of `summary` is in: the record a scene with units adds as `units`."""
    length, energy = units
    unit = unit_names(units)
    record = {"scene": {"length": length, "energy": energy},
              "kT": f"k_B * {TEMPERATURE} K", "bp": "0.34 nm"}
    for key, dimension in REPORTED.items():
        table, _, name = key.partition(".")
        if table in summary and (not name or name in summary[table]):
            record[key] = unit[dimension] if dimension in unit else dimension
    record["tables"] = (f"s, x, y, z in {length}; curvature, torsion, k3, xi_rate in {unit[CURVATURE]}; "
                        f"force (F_n, F_b, F_t) in {unit[FORCE]}; moment in {energy}; B in {unit[STIFFNESS]}; "
                        f"residual (dif_1, dif_2, dif_3) in {unit[RESIDUAL]}")
    record["computed"] = "each error_estimate in the unit of its quantity; seconds in s"
    return record


RESIDUAL = (-2, 1)  # the left sides of (dif_1)-(dif_3): M3 k_F' is an energy per length squared
NORMALISED = "1 (normalised: see eigenvalue_normalisation)"
REPORTED = {
    "length": LENGTH, "initial_radius": LENGTH, "closure_gap": LENGTH, "critical_length": LENGTH,
    "critical_length_error": LENGTH, "conjugate_points": LENGTH, "tolerance": LENGTH,
    "constants.ring_curvature": CURVATURE, "constants.ring_a0": STIFFNESS, "constants.ring_b0": STIFFNESS,
    "constants.ring_c0": FORCE, "constants.torsional_moment": MOMENT, "constants.moment_constant": MOMENT,
    "constants.tension": FORCE, "constants.helix_curvature": CURVATURE, "constants.helix_torsion": CURVATURE,
    "critical_torsional_moment": MOMENT, "critical_torsional_moment_error": MOMENT,
    "critical_torsional_moment_bound": MOMENT, "force_max": FORCE,
    "axis_angle": "rad", "total_turning": "rad",
    "excess_twist_turns": "turn", "critical_excess_twist_turns": "turn", "critical_excess_twist_turns_error": "turn",
    "lowest_eigenvalues": NORMALISED, "lowest_eigenvalues_error": NORMALISED, "eigenvalue_lower_bound": NORMALISED,
    "monodromy_counts_below": NORMALISED, "force_magnitude_spread": FORCE, "equilibrium_residual_at": LENGTH,
    "equilibrium_residual_max": RESIDUAL, "equilibrium_rounding_bound": RESIDUAL, "residual_max": RESIDUAL,
    "closure_gap_relative": "1 (relative to the length)", "force_spread_relative": "1 (relative to the force)",
    "zero_mode_residual": "1 (relative)", "seconds": "s",
    "constants.lancret_ratio": "1 (k_F / tau_F)", "constants.branch_sign": "1", "constants.force_x": FORCE,
    "constants.force_y": FORCE, "constants.force_magnitude": FORCE, "constants.moment_at_0": MOMENT,
    "constants.stiffness_min": STIFFNESS, "constants.stiffness_max": STIFFNESS,
}
