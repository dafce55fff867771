"""Scene files (TOML): schema, validation and the errors a user can act on."""
import difflib
import math
import re
import tomllib
import unicodedata
import weakref
from dataclasses import dataclass, field
from pathlib import Path


from .errors import SceneError
from .expressions import Profile
from .formula import FUNCTIONS, exact_number, parse
from .budgets import MAX_NODES
from . import units as scene_units
from .vectors import unit

FAMILIES = {
    "ring": {"curvature", "a0", "b0", "c0"},
    "planar": {"moment_constant", "initial_curvature", "closed"},
    "generalized-helix": {"lancret_ratio", "initial_curvature"},
    "circular-helix": {"curvature", "torsion"},
    "straight": {"tension"},
    "lancret": {"lambda", "energy", "D", "s0", "lancret_ratio", "branch"},
    "elastica": {"initial_curvature", "force", "initial_curvature_d1", "initial_curvature_d2"},
    "design": {"target_curvature", "target_csv", "member", "uniform_value", "B0", "B0_d1", "B0_d2", "closed",
               "target_torsion", "lancret_ratio", "branch", "lambda"},
}
NON_NUMBERS = {"closed", "branch", "force", "target_curvature", "target_csv", "target_torsion", "member"}  # [solution] keys read by the family
MEMBERS = ("uniform", "initial")
BRINGS_ITS_OWN_B = {"ring": "(ring): give curvature, a0, b0, c0 in [solution] (or a constant bending with curvature "
                            "alone: the homogeneous ring, c0 = B K^2)",
                    "lancret": "(lancret_B_of_w): give lambda, energy, D, s0, lancret_ratio in [solution]",
                    "design": "(inverse_stiffness): give target_curvature or target_csv in [solution]"}
COMMON_SOLUTION_KEYS = {"family", "expect", "initial_frame", "initial_position"}
WANTS = ("curvature", "torsion", "centerline", "frenet-frame", "material-frame", "twist-density", "force",
         "moment", "residual", "stiffness", "stability", "figure")
TABLES = {
    "rod": {"length", "bending", "twisting", "torsional_moment"},
    "parameters": None,  # any identifier
    "solution": None,  # checked against the family
    "output": {"want", "samples", "tolerance", "max_nodes"},
    "sweep": None,  # read by `rods sweep` (simulate.sweep); a scene run ignores it
    "units": {"length", "energy"},  # the scene's units (simulate.scene.units; needs pint)
}
EXPECTATIONS = ("equilibrium", "not-an-equilibrium")
MAX_FILE_BYTES = 1 << 20


@dataclass(frozen=True, eq=False)  # a scene is data: equal to itself only, changed by dataclasses.replace
class Scene:
    path: Path
    length: float
    bending: Profile
    twisting: Profile
    torsional_moment: float
    family: str
    settings: dict
    want: tuple
    samples: int
    tolerance: float
    expect: str = "equilibrium"
    initial_frame: tuple = None
    initial_position: tuple = None
    parameters: dict = field(default_factory=dict)
    max_nodes: int = MAX_NODES  # budget of each adaptive integral
    allowed_folders: tuple = ()  # folders besides the scene's own (and below) that it may read files from
    units: tuple = None  # (length unit, energy unit) of a scene with a [units] table; its numbers are in them
    numbers_in: tuple = None  # set by `check`: the units its numbers were converted to (() without units)

    @property
    def name(self):
        return self.path.stem


def nearest(key, allowed):
    """' (did you mean ...?)' for the allowed name nearest to `key`, or ''."""
    near = difflib.get_close_matches(key, sorted(allowed), n=1, cutoff=0.6)
    return f" (did you mean {near[0]!r}?)" if near else ""


def _check_keys(where, table, allowed):
    for key in table:
        if key not in allowed:
            raise SceneError(where, f"unknown key {key!r}{nearest(key, allowed)}; allowed: {', '.join(sorted(allowed))}")


def _number_hint(value):
    """What a string given for a number most likely meant: a quoted number, or a unit glued to its number."""
    if not isinstance(value, str):
        return ""
    try:
        float(value)
        return " (write the number without quotes)"
    except ValueError:
        pass
    if re.fullmatch(r"\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?[A-Za-z\u00b5\u03bc\u00c5].*", value):
        return " (a number with a unit takes a space before the unit, \"42.84 nm\", and a [units] table)"
    return ""


def plain(value):
    """A numpy number or array as the Python number or (nested) list it holds, to be judged as a file's
    value is (numpy is not imported for it); any other value as it is."""
    if type(value).__module__.split(".")[0] == "numpy" and hasattr(value, "tolist"):
        return value.tolist()
    return value


def _number(where, value, positive=False, integer=False, nonnegative=False, unit=""):
    """The number `value`, refused unless finite (and positive, whole, not negative as asked); `unit` (" nm")
    follows the number in a refusal of a scene with [units], whose numbers are already converted."""
    value = plain(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(where, f"expected a number, got {value!r}{_number_hint(value)}")
    if not math.isfinite(value):
        raise SceneError(where, f"{value!r} is not a finite number")
    if integer and not isinstance(value, int):
        raise SceneError(where, f"expected a whole number, got {value!r}")
    if positive and value <= 0:
        raise SceneError(where, f"must be positive, got {value!r}{unit}")
    if nonnegative and value < 0:
        raise SceneError(where, f"must not be negative, got {value!r}{unit}")
    return value


def _unit(units, field):
    """' unit' of a [rod], [solution] or [output] field (dotted: "rod.length") in a scene with units, else ''."""
    unit = None if not units else scene_units.field_unit(field, units)
    return f" {unit}" if unit else ""


def _kind(value):
    """How a TOML value reads to a user: 'a table', 'a list', 'the number 3', ..."""
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"the string {value!r}"
    return f"a {type(value).__name__}"


def _vector(where, value):
    value = plain(value)
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise SceneError(where, f"expected a list of three numbers, got {value!r}")
    return tuple(float(_number(where, x)) for x in value)


def load(path, allowed_folders=()):
    """Read and validate a scene file; every problem raises SceneError naming file, table and key.
    Files it names (target_csv) are read from its folder and below, or from `allowed_folders`."""
    path = Path(path)
    label = f"scene {path.name}"
    return loads(_read(path, label), path, allowed_folders)


def _read(path, label):
    try:
        size = path.stat().st_size
        if path.is_dir():
            raise SceneError(label, "is a folder, not a scene file")
        if size > MAX_FILE_BYTES:
            raise SceneError(label, f"{size} bytes: larger than a scene file can be ({MAX_FILE_BYTES} bytes)")
        return path.read_bytes().decode("utf-8-sig")  # a byte-order mark is no part of the text
    except FileNotFoundError:
        raise SceneError(label, "file not found") from None
    except PermissionError:
        raise SceneError(label, "cannot be read (permission denied)") from None
    except UnicodeDecodeError as error:
        raise SceneError(label, f"not UTF-8 text (byte {error.start})") from None
    except OSError as error:
        raise SceneError(label, f"cannot be read ({error.strerror})") from None


def loads(text, path="scene.toml", allowed_folders=()):
    """Validate scene text (TOML); `path` names it in messages and gives the output folder's name."""
    path = Path(path)
    label = f"scene {path.name}"
    if not isinstance(text, str):
        raise SceneError(label, f"expected the text of a scene file, got {type(text).__name__}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SceneError(label, f"not valid TOML ({error})") from None
    return from_document(data, path, allowed_folders)


def from_document(data, path="scene.toml", allowed_folders=()):
    """Validate a scene already read from TOML (a dict of tables), as `loads` does."""
    path = Path(path)
    label = f"scene {path.name}"
    _check_keys(label, data, TABLES)
    for name in ("rod", "solution", "output", "parameters", "units"):
        if name not in data and name not in ("parameters", "units"):
            raise SceneError(label, f"missing table [{name}]")
        if name in data and not isinstance(data[name], dict):
            raise SceneError(label, f"[{name}] must be a table, got {_kind(data[name])}")

    rod, solution, output = data["rod"], data["solution"], data["output"]
    _check_keys(f"{label}: [rod]", rod, TABLES["rod"])
    _check_keys(f"{label}: [output]", output, TABLES["output"])
    if "family" not in solution:
        raise SceneError(f"{label}: [solution]", f"missing key 'family'; one of: {', '.join(FAMILIES)}")
    family = _family(label, solution["family"])
    _check_keys(f"{label}: [solution]", solution, FAMILIES[family] | COMMON_SOLUTION_KEYS)
    if "length" not in rod:
        raise SceneError(f"{label}: [rod]", "missing key 'length'")
    if family in BRINGS_ITS_OWN_B and "bending" in rod and family != "ring":  # a ring's constant B: check decides
        raise SceneError(f"{label}: [rod] bending", f"the {family} family takes B(s) from {BRINGS_ITS_OWN_B[family]}")
    if family not in BRINGS_ITS_OWN_B and "bending" not in rod:
        raise SceneError(f"{label}: [rod]", "missing key 'bending'")
    if "want" not in output:
        raise SceneError(f"{label}: [output]", f"missing key 'want'; any of: {', '.join(WANTS)}")
    want = output["want"]
    if not isinstance(want, list) or not want:
        raise SceneError(f"{label}: [output] want", f"expected a non-empty list, got {want!r}")
    settings = {key: solution[key] for key in FAMILIES[family] if key in solution}
    frame = solution.get("initial_frame")
    if frame is not None and not isinstance(frame, dict):
        raise SceneError(f"{label}: [solution] initial_frame", f"expected a table with keys tangent and normal, got "
                                                               f"{_kind(frame)}")
    scene = Scene(path, rod["length"], rod.get("bending"), rod.get("twisting"), rod.get("torsional_moment", 0.0),
                  family, settings, tuple(want), output.get("samples", 1001), output.get("tolerance", 1e-10),
                  solution.get("expect", "equilibrium"), frame, solution.get("initial_position"),
                  data.get("parameters", {}), output.get("max_nodes", MAX_NODES), allowed_folders, data.get("units"))
    return check(scene)


_CHECKED = weakref.WeakSet()  # the scenes `check` made: valid, and immutable but for their settings' contents


def check(scene):
    """The one validation of a Scene, however it was made (loads, load, dataclasses.replace): a valid
    scene with its values normalised (numbers as floats, a stiffness given as text parsed with the
    scene's parameters), or SceneError with the message the command line prints."""
    if scene in _CHECKED:
        return scene
    path = scene.path
    if not isinstance(path, (str, Path)):
        raise SceneError("scene", f"path: expected the scene file's path (a str or a Path), got {_kind(path)}")
    path = Path(path)
    label = f"scene {path.name}"
    parameters = _parameters(label, scene.parameters)
    units = scene_units.scene_units(f"{label}: [units]", scene.units)
    _same_units(label, scene.numbers_in, units)
    family = _family(label, scene.family)
    settings = _settings(label, family, scene.settings, units)
    rod = {key: _in_units(f"{label}: [rod] {key}", getattr(scene, key), units, dimension,
                          formula=key in ("bending", "twisting"))
           for key, dimension in scene_units.ROD_FIELDS.items()}
    length = float(_number(f"{label}: [rod] length", rod["length"], positive=True, unit=_unit(units, "rod.length")))
    bending = _bending(label, family, rod["bending"], parameters, units, settings)
    twisting = None if rod["twisting"] is None else _stiffness(f"{label}: [rod] twisting", rod["twisting"], parameters,
                                                                units, orders=2, symbol="C")
    moment = float(_number(f"{label}: [rod] torsional_moment", rod["torsional_moment"]))
    expect = scene.expect
    if not isinstance(expect, str) or expect not in EXPECTATIONS:
        raise SceneError(f"{label}: [solution] expect", f"must be one of {', '.join(EXPECTATIONS)}, got {expect!r}")
    frame = None if scene.initial_frame is None else _frame(f"{label}: [solution] initial_frame", scene.initial_frame)
    position = None if scene.initial_position is None else _position(f"{label}: [solution] initial_position",
                                                                     scene.initial_position, units)
    want = _wants(label, scene.want)
    samples = int(_number(f"{label}: [output] samples", scene.samples, integer=True))
    if samples < 2 or samples > 10**7:
        raise SceneError(f"{label}: [output] samples", f"must be between 2 and 10^7, got {samples}")
    tolerance = _in_units(f"{label}: [output] tolerance", scene.tolerance, units, scene_units.OUTPUT_FIELDS["tolerance"])
    tolerance = float(_number(f"{label}: [output] tolerance", tolerance, positive=True, unit=_unit(units, "output.tolerance")))
    max_nodes = int(_number(f"{label}: [output] max_nodes", scene.max_nodes, integer=True))
    if not 64 <= max_nodes <= 2 ** 26:
        raise SceneError(f"{label}: [output] max_nodes", f"must be between 64 and 2^26, got {max_nodes}")
    folders = scene.allowed_folders
    if isinstance(folders, (str, Path)) or not all(isinstance(f, (str, Path)) for f in folders):
        raise SceneError(label, f"allowed_folders: expected a tuple of folders, got {folders!r}")
    checked = Scene(path, length, bending, twisting, moment, family, settings, want, samples, tolerance, expect, frame,
                    position, parameters, max_nodes, tuple(Path(f) for f in folders), units, units or ())
    _validate_family(checked, label)
    _CHECKED.add(checked)
    return checked


def _same_units(label, numbers_in, units):
    """A checked scene's numbers are in the units they were converted to: a scene made from it by
    dataclasses.replace with other units would relabel them unconverted, so it is refused."""
    if numbers_in is None or tuple(numbers_in) == (units or ()):
        return
    def shown(given):
        return f"length {given[0]!r}, energy {given[1]!r}" if given else "none (plain numbers)"
    raise SceneError(f"{label}: units", f"changed from {shown(tuple(numbers_in))} to {shown(units)}, but the scene's "
                                        "numbers were already converted to the old units and would be relabelled, not "
                                        "converted; write the scene's numbers in the new units, or reload the scene "
                                        "file with the new [units] table")


def _in_units(where, value, units, dimension, formula=False):
    """A value given with a unit ("126 bp") as a number in the scene's units; any other value as it is
    (a string that starts with a number but has a unit outside the grammar is refused, unless the
    field takes a formula, whose own parser then judges it)."""
    if isinstance(value, str) and scene_units.is_quantity(value):
        return scene_units.convert(where, value, dimension, units)
    unit = None if formula else scene_units.unit_outside_grammar(value)
    if unit is not None:
        raise SceneError(where, f"{value!r}: the unit part {unit!r} is not in the unit grammar "
                                f"({scene_units.GRAMMAR})")
    return value


def _stiffness(where, given, parameters, units, **profile):
    """_profile of a field that takes a formula or a number with a unit: in a scene with [units], text that is
    no formula but starts with a number says that its unit part is not in the unit grammar."""
    try:
        return _profile(where, given, parameters, **profile)
    except SceneError as error:
        unit = scene_units.unit_outside_grammar(given) if units is not None else None
        if unit is None:
            raise
        raise SceneError(where, f"{given!r} is neither an expression nor a number with a unit: its unit part {unit!r} "
                                f"is not in the unit grammar ({scene_units.GRAMMAR})") from error


def _position(where, value, units):
    """[solution] initial_position: three lengths (numbers, or with a length unit: "4 nm")."""
    value = plain(value)
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise SceneError(where, f"expected a list of three numbers, got {value!r}")
    return _vector(where, [_in_units(where, x, units, scene_units.LENGTH) for x in value])


class FamilyBending(Profile):
    """The [rod] bending of a family that brings its own B (ring, lancret, design) when none is given: B = 1
    stands in for it, and is told apart from a bending = "1" that the scene does give. `source`: the constant
    [rod] bending a homogeneous ring was given (its c0 = B K^2), or None."""

    def __init__(self, where, source=None):
        super().__init__(parse("1", {}, where), "1", where)
        self.source = source


def _bending(label, family, given, parameters, units, settings):
    """[rod] bending as a Profile. A family that brings its own B takes none (FamilyBending), except that a
    ring takes a constant B with its curvature alone: the homogeneous ring, c0 = B K^2 (settings gains c0)."""
    where = f"{label}: [rod] bending"
    if given is None or isinstance(given, FamilyBending):
        if family not in BRINGS_ITS_OWN_B:
            raise SceneError(f"{label}: [rod]", "missing key 'bending'")
        return given if isinstance(given, FamilyBending) else FamilyBending(where)
    bending = _stiffness(where, given, parameters, units)
    if family not in BRINGS_ITS_OWN_B:
        return bending
    stiffness_keys = sorted({"a0", "b0", "c0"} & set(settings))
    if family == "ring" and stiffness_keys:  # whatever its spelling ("1", "1.0", "2/2"): B is given twice
        raise SceneError(where, f"{bending.text!r} and [solution] {', '.join(stiffness_keys)} both give the ring's B: give "
                                "either a constant bending with curvature alone (the homogeneous ring, c0 = B K^2) or "
                                "a0, b0, c0 without bending ((ring): B = a0 cos Ks + b0 sin Ks + c0 / K^2)")
    if _homogeneous_ring(family, bending, settings):
        settings["c0"] = _ring_c0(label, bending, settings["curvature"])
        return FamilyBending(where, source=bending.text)
    raise SceneError(where, f"the {family} family takes B(s) from {BRINGS_ITS_OWN_B[family]}")


def _ring_c0(label, profile, curvature):
    """c0 = B K^2 of (ring) with a0 = b0 = 0 (B = c0 / K^2), refused where B is not positive or float64
    cannot hold c0."""
    bending = float(profile(0.0))
    if not bending > 0:
        raise SceneError(f"{label}: [rod] bending", f"{profile.text!r} is not positive (B = {bending:g}): a ring's "
                                                    "stiffness B = c0 / K^2 must be > 0")
    try:
        c0 = bending * curvature ** 2
    except OverflowError:
        c0 = math.inf
    if not math.isfinite(c0) or c0 == 0:
        what = "overflows" if c0 else "underflows to 0"
        raise SceneError(f"{label}: [solution] curvature = {curvature:g}", f"the ring's c0 = B K^2 = {bending:g} x ({curvature:g})^2 "
                                                             f"{what} in float64: choose units nearer the rod's scale")
    return c0


def _homogeneous_ring(family, bending, solution):
    """A ring given by a constant [rod] bending B and curvature K alone: (ring) with c0 = B K^2, a0 = b0 = 0."""
    if family != "ring" or {"a0", "b0", "c0"} & set(solution) or "curvature" not in solution:
        return False
    return not _mentions_s(bending.tree)


def _mentions_s(tree):
    return tree == ("s",) or isinstance(tree, tuple) and any(_mentions_s(part) for part in tree)


def _family(label, family):
    if not isinstance(family, str):
        raise SceneError(f"{label}: [solution] family", f"expected a name, got {_kind(family)}; one of: {', '.join(FAMILIES)}")
    if family not in FAMILIES:
        raise SceneError(f"{label}: [solution] family", f"unknown family {family!r}{nearest(family, FAMILIES)}; "
                                                         f"one of: {', '.join(FAMILIES)}")
    return family


def _parameters(label, given):
    """name -> exact number node; a name is ASCII (Python folds other letters: NFKC) and not s, pi or a function."""
    if not isinstance(given, dict):
        raise SceneError(f"{label}: [parameters]", f"must be a table, got {_kind(given)}")
    parameters = {}
    for key, value in given.items():
        where = f"{label}: [parameters] {key}"
        if not isinstance(key, str) or not key.isidentifier() or key in ("s", "pi") or key in FUNCTIONS:
            raise SceneError(where, "a parameter name must be an identifier other than s, pi and the function names")
        if not key.isascii():
            folded = unicodedata.normalize("NFKC", key)
            raise SceneError(where, f"a parameter name must be ASCII: {key!r} holds {_non_ascii(key)}, and an expression "
                                    f"reads it as {folded!r}")
        is_node = isinstance(value, tuple) and value and value[0] in ("number", "float")  # a Scene's own (exact) value
        parameters[key] = value if is_node else exact_number(_number(where, value), where)
    return parameters


def _non_ascii(text):
    return ", ".join(f"{c!r} (U+{ord(c):04X})" for c in dict.fromkeys(text) if not c.isascii())


def _profile(where, given, parameters, orders=3, symbol="B"):
    """A Profile from scene text (a string or a number) or an existing Profile, read with `parameters`."""
    given = plain(given)
    text = given.text if isinstance(given, Profile) else given
    if isinstance(given, Profile) and not isinstance(text, (str, int, float)):
        return given  # built in code from a tree, not from text
    tree = parse(text, parameters, where)
    if isinstance(given, Profile) and given.tree == tree and given.where == where:
        return given  # the same profile: keep what it has proved and derived
    return Profile(tree, str(text), where, orders=orders, symbol=symbol)


def _settings(label, family, given, units=None):
    """A fresh copy of the family's [solution] keys, numbers checked (a caller's dict is never changed);
    a number given with a unit is converted to the scene's units."""
    if not isinstance(given, dict):
        raise SceneError(f"{label}: [solution]", f"must be a table, got {_kind(given)}")
    allowed = FAMILIES[family] | ({"target"} if family == "design" else set())  # target: derived below, again
    _check_keys(f"{label}: [solution]", {k: v for k, v in given.items() if k != "target"}, FAMILIES[family] | COMMON_SOLUTION_KEYS)
    settings = {}
    for key, value in given.items():
        if key in allowed and key != "target":
            where = f"{label}: [solution] {key}"
            value = plain(value)
            if key in scene_units.SOLUTION_FIELDS:
                value = _in_units(where, value, units, scene_units.SOLUTION_FIELDS[key])
            settings[key] = value if key in NON_NUMBERS else float(_number(where, value))
    return settings


def _frame(where, frame):
    """initial_frame: a table (a dict) {tangent, normal}, as a file writes it, or the pair (tangent, normal) a
    checked Scene holds; each a vector of three numbers (lists, tuples or numpy arrays)."""
    if isinstance(frame, dict):
        _check_keys(where, frame, {"tangent", "normal"})
        if set(frame) != {"tangent", "normal"}:
            raise SceneError(where, "needs both tangent and normal")
        frame = (frame["tangent"], frame["normal"])
    frame = plain(frame)
    if not isinstance(frame, (tuple, list)) or len(frame) != 2:
        raise SceneError(where, f"expected a table with keys tangent and normal, got {_kind(frame)}")
    frame = (_vector(f"{where}.tangent", frame[0]), _vector(f"{where}.normal", frame[1]))
    directions = [unit(v) for v in frame]
    for name, vector, direction in zip(("tangent", "normal"), frame, directions):
        if direction is None:
            what = "is zero" if all(math.isfinite(x) for x in vector) else "has a component that is not finite"
            raise SceneError(f"{where}.{name}", f"{what}: it must give a direction, got {list(vector)}")
    tangent, normal = directions
    along = sum(a * b for a, b in zip(tangent, normal))
    rest = math.sqrt(max(0.0, 1.0 - along * along))  # the sine of the angle between them
    if not rest > 1e-12:
        raise SceneError(f"{where}.normal", f"must not be parallel to the tangent, got {list(frame[1])}")
    return frame


def _wants(label, want):
    want = plain(want)
    if isinstance(want, str):
        want = (want,)
    if not isinstance(want, (tuple, list)) or not want:
        raise SceneError(f"{label}: [output] want", f"expected a non-empty list, got {want!r}")
    for item in want:
        if not isinstance(item, str) or item not in WANTS:
            raise SceneError(f"{label}: [output] want", f"unknown quantity {item!r}{nearest(str(item), WANTS)}; "
                                                        f"any of: {', '.join(WANTS)}")
    return tuple(dict.fromkeys(want))


def closes(scene):
    """The centerline is closed: a planar closed = true rod, or a ring whose length is whole turns."""
    if scene.family in ("planar", "design"):
        return scene.settings.get("closed") is True
    if scene.family == "ring":
        turns = scene.length * scene.settings["curvature"] / (2 * math.pi)
        return round(turns) >= 1 and abs(turns - round(turns)) <= 1e-9 * turns
    return False


def check_wants(scene, label):
    """What the wanted quantities need of the scene, checked again when a caller changes want."""
    needs_twist = {"material-frame", "twist-density", "stability"} & set(scene.want)
    if needs_twist and scene.twisting is None:
        raise SceneError(f"{label}: [rod]", f"missing key 'twisting': {', '.join(sorted(needs_twist))} needs C(s)")


def _validate_family(scene, label):
    where = f"{label}: [solution]"
    settings = scene.settings
    check_wants(scene, label)
    if scene.family == "generalized-helix":
        given = {"lancret_ratio", "initial_curvature"} & set(settings)
        if len(given) != 1:
            raise SceneError(where, "give exactly one of lancret_ratio, initial_curvature")
        if scene.torsional_moment == 0:
            raise SceneError(f"{label}: [rod] torsional_moment", "a generalized helix needs M3 != 0 (tau_F = M3 / B)")
    if scene.family == "planar":
        given = {"moment_constant", "initial_curvature"} & set(settings)
        closed = settings.get("closed", False)
        if not isinstance(closed, bool):
            raise SceneError(f"{where} closed", f"expected true or false, got {closed!r}")
        if len(given) + bool(closed) != 1:
            raise SceneError(where, "give exactly one of moment_constant, initial_curvature, closed = true")
        for key in given:  # k_F = c / B is a curvature: positive (c = 0 is the straight rod, its own family)
            _number(f"{where} {key}", settings[key], positive=True, unit=_unit(scene.units, f"solution.{key}"))
    if scene.family == "ring":
        for key in ("curvature",):
            if key not in settings:
                raise SceneError(where, f"missing key {key!r}")
        _number(f"{where} curvature", settings["curvature"], positive=True, unit=_unit(scene.units, "solution.curvature"))
    if scene.family == "lancret":
        for key in ("lambda", "energy", "s0", "lancret_ratio"):
            if key not in settings:
                raise SceneError(where, f"missing key {key!r}")
        for key in ("lambda", "energy", "lancret_ratio"):
            _number(f"{where} {key}", settings[key], positive=True)
        settings.setdefault("D", 0.0)
        if settings["D"] != 0:
            raise SceneError(f"{where} D", f"D = {settings['D']!r}: w(s) has a closed form only for D = 0; for D != 0 the "
                                           "toolkit derives the quadrature s(w) (lancret_quadrature), which scenes do not invert")
        branch = settings.setdefault("branch", "inner" if scene.torsional_moment > 0 else "outer")
        if branch not in ("inner", "outer"):
            raise SceneError(f"{where} branch", f"expected 'inner' (0 < w < M3) or 'outer' (w < 0), got {branch!r}")
        if branch == "inner" and not scene.torsional_moment > 0:
            raise SceneError(f"{where} branch", "the inner branch 0 < u < M3 needs M3 > 0")
    if scene.family == "elastica":
        _validate_elastica(scene, where, label)
    if scene.family == "straight" and "tension" in settings:
        settings["tension"] = float(_number(f"{where} tension", settings["tension"]))
    if scene.family == "design":
        _validate_design(scene, where, label)
    if "stiffness" in scene.want and scene.family != "design":
        raise SceneError(f"{label}: [output] want", "'stiffness' is the designed B of the design family")
    if scene.family == "circular-helix":
        for key in ("curvature", "torsion"):
            if key not in settings:
                raise SceneError(where, f"missing key {key!r}")
            if settings[key] == 0:
                raise SceneError(f"{where} {key}", "must be nonzero for a circular helix")


def _validate_elastica(scene, where, label):
    settings = scene.settings
    if scene.torsional_moment != 0:
        raise SceneError(f"{label}: [rod] torsional_moment", f"the elastica has M3 = 0 ((p1): M3 k_F' = 0), got {scene.torsional_moment!r}")
    if "initial_curvature" not in settings:
        raise SceneError(where, "missing key 'initial_curvature' (k_F(0))")
    rates = {"initial_curvature_d1", "initial_curvature_d2"} & set(settings)
    if ("force" in settings) == bool(rates) or rates and len(rates) != 2:
        raise SceneError(where, "give either force = [F . t, F . n] at s = 0, or both initial_curvature_d1 and initial_curvature_d2")
    if "force" in settings:
        force = settings["force"]
        if not isinstance(force, (list, tuple)) or len(force) != 2:
            raise SceneError(f"{where} force", f"expected [F . t, F . n] (two numbers), got {force!r}")
        settings["force"] = tuple(float(_number(f"{where} force", x)) for x in force)


def _validate_design(scene, where, label):
    settings = scene.settings
    given = {"target_curvature", "target_csv", "target_torsion"} & set(settings)
    if len(given) != 1:
        raise SceneError(where, "give exactly one of target_curvature (an expression in s), target_csv (a file of s,kF) "
                                "and target_torsion (a generalized helix, with lancret_ratio)")
    helix_keys = {"lancret_ratio", "branch", "lambda"} & set(settings)
    if "target_torsion" in settings:
        _validate_helix_design(scene, where, label)
        return
    if helix_keys:
        raise SceneError(f"{where} {sorted(helix_keys)[0]}", "belongs to a helix design (target_torsion)")
    if scene.torsional_moment != 0:
        raise SceneError(f"{label}: [rod] torsional_moment", "inverse design is for the planar M3 = 0 equilibrium (elastica)")
    member = settings.setdefault("member", "uniform")
    if member not in MEMBERS:
        raise SceneError(f"{where} member", f"expected one of {', '.join(MEMBERS)}, got {member!r}{nearest(str(member), MEMBERS)}")
    initial = {"B0", "B0_d1", "B0_d2"} & set(settings)
    if member == "initial" and len(initial) != 3:
        raise SceneError(where, "member = 'initial' needs B0, B0_d1 and B0_d2 (B, B' and B'' at s = 0)")
    if member == "uniform" and initial:
        raise SceneError(f"{where} {sorted(initial)[0]}", "B0, B0_d1, B0_d2 pick the 'initial' member; member is 'uniform'")
    if "uniform_value" in settings:
        if member != "uniform":
            raise SceneError(f"{where} uniform_value", "belongs to member = 'uniform'")
        _number(f"{where} uniform_value", settings["uniform_value"], positive=True)
    if "B0" in settings:
        _number(f"{where} B0", settings["B0"], positive=True)
    closed = settings.get("closed", False)
    if not isinstance(closed, bool):
        raise SceneError(f"{where} closed", f"expected true or false, got {closed!r}")
    if "target_curvature" in settings:
        text = settings["target_curvature"]
        settings["target"] = Profile(parse(text, scene.parameters, f"{where} target_curvature"), str(text),
                                     f"{where} target_curvature", orders=3, symbol="k_F")
    else:
        settings["target"] = _csv_target(scene, f"{where} target_csv", settings["target_csv"])


HELIX_BRANCHES = ("free", "lancret")


def _validate_helix_design(scene, where, label):
    settings = scene.settings
    for key in ("member", "uniform_value", "B0", "B0_d1", "B0_d2", "closed"):
        if key in settings:
            raise SceneError(f"{where} {key}", "belongs to a planar design (target_curvature or target_csv)")
    if "lancret_ratio" not in settings:
        raise SceneError(where, "a helix design needs lancret_ratio (beta = k_F / tau_F)")
    _number(f"{where} lancret_ratio", settings["lancret_ratio"], positive=True)  # k_F = beta tau_F > 0 with tau_F > 0
    branch = settings.setdefault("branch", "free")
    if branch not in HELIX_BRANCHES:
        raise SceneError(f"{where} branch", f"expected one of {', '.join(HELIX_BRANCHES)}, got {branch!r}{nearest(str(branch), HELIX_BRANCHES)}")
    if branch == "lancret":
        if "lambda" not in settings:
            raise SceneError(where, "branch = 'lancret' needs lambda (B = lambda (M3 - w) w^2)")
        _number(f"{where} lambda", settings["lambda"], positive=True)
    elif "lambda" in settings:
        raise SceneError(f"{where} lambda", "belongs to branch = 'lancret'")
    elif not scene.torsional_moment > 0:
        raise SceneError(f"{label}: [rod] torsional_moment", "the free-standing helix has B = M3 / tau_F with tau_F > 0: "
                                                            f"M3 must be positive, got {scene.torsional_moment!r}")
    text = settings["target_torsion"]
    settings["target"] = Profile(parse(text, scene.parameters, f"{where} target_torsion"), str(text),
                                 f"{where} target_torsion", orders=3, symbol="tau_F")


def _csv_target(scene, where, name):
    """The samples s,kF of a CSV file (in the scene's folder or below, or an allowed folder), as numbers;
    nothing in it is evaluated or echoed."""
    if not isinstance(name, str) or not name:
        raise SceneError(where, f"expected a file name, got {name!r}")
    path = _readable(scene, where, name)
    text = _read(path, where)
    rows = [line.split(",") for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    if rows and not _is_number(rows[0][0]):
        header, rows = rows[0], rows[1:]
        if [h.strip() for h in header][:2] != ["s", "kF"]:
            raise SceneError(where, f"{name}: the header must be s,kF (its first row is neither that header nor two numbers)")
    samples = []
    for number, row in enumerate(rows, 1):
        if len(row) != 2 or not all(_is_number(x) for x in row):
            problem = f"{len(row)} fields" if len(row) != 2 else "a field that is not a finite number"
            raise SceneError(where, f"{name}: data row {number}: expected two numbers s,kF, found {problem}")
        samples.append((float(row[0]), float(row[1])))
    if len(samples) < 8:
        raise SceneError(where, f"{len(samples)} samples: at least 8 are needed for a fit")
    s_values = [a for a, _ in samples]
    if any(b <= a for a, b in zip(s_values, s_values[1:])):
        raise SceneError(where, "s must increase from row to row")
    if s_values[0] > 0 or s_values[-1] < scene.length:
        raise SceneError(where, f"the samples cover [{s_values[0]:g}, {s_values[-1]:g}], not the rod [0, {scene.length:g}]")
    return tuple(samples)


def _readable(scene, where, name):
    """The file `name` names, relative to the scene's folder: refused outside that folder (and below)
    unless it lies in one of the scene's allowed folders (rods scene --allow-files DIR)."""
    home = scene.path.parent
    path = (home / name).resolve()  # an absolute name stays absolute; links and .. are followed
    roots = [home.resolve()] + [Path(folder).resolve() for folder in scene.allowed_folders]
    if not any(path.is_relative_to(root) for root in roots):
        allowed = ", ".join(str(root) for root in roots)
        raise SceneError(where, f"{name!r} lies outside the scene's folder; files are read from {allowed} and below "
                                "(allow another folder with rods scene --allow-files DIR)")
    return path


def _is_number(text):
    try:
        value = float(text)
    except ValueError:
        return False
    return math.isfinite(value)
