"""Physical units in scenes (simulate/scene/units.py; pint is a core dependency): parsing, dimensions, refusals,
the DNA rings in nm/kT, bp and m/J, and the excess twist at the loss of stability (Michell)."""
import dataclasses
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rods
from simulate.scene import units
from simulate.scene.errors import SceneError
from simulate.scene.schema import check
from tests.strategies import unit_factors

import pint  # a core dependency: every install has it
SCENES = Path(__file__).resolve().parents[2] / "scenes"
KT = 298.15 * 1.380649e-23  # J: k_B (exact in SI) times the toolkit's temperature
BP = 0.34e-9  # m


def _text(rod, units_table='length = "nm"\nenergy = "kT"', solution='curvature = "1/126 turn/bp"'):
    return (f"[units]\n{units_table}\n[rod]\n{rod}\n[solution]\nfamily = \"ring\"\n{solution}\n"
            "[output]\nwant = [\"stability\"]\nsamples = 51\n")


def _ring(*arguments, **keywords):
    return rods.loads(_text(*arguments, **keywords), "dna.toml")


DNA_ROD = 'length = "126 bp"\nbending = "50 kT nm"\ntwisting = "86 kT nm"\ntorsional_moment = "2 kT"'


def test_kt_and_the_base_pair_are_this_registrys_own_and_kt_is_not_the_kilotesla():
    ureg = units.registry("test")
    assert (1 * ureg.parse_units("kT")).to("J").magnitude == pytest.approx(KT, rel=1e-12)
    assert (1 * ureg.parse_units("bp")).to("nm").magnitude == pytest.approx(0.34, rel=1e-15)
    assert "base_pair" not in pint.UnitRegistry() and "base_pair" not in pint.get_application_registry()


def test_quantities_are_converted_to_the_scenes_units():
    scene = _ring(DNA_ROD)
    assert scene.units == ("nm", "kT")
    assert scene.length == pytest.approx(126 * 0.34, rel=1e-15)
    assert scene.twisting(0.0) == pytest.approx(86.0, rel=1e-15)
    assert scene.torsional_moment == pytest.approx(2.0, rel=1e-15)
    assert scene.settings["curvature"] == pytest.approx(2 * math.pi / (126 * 0.34), rel=1e-15)
    # a constant B on a ring is (ring) with c0 = B K^2
    assert scene.settings["c0"] / scene.settings["curvature"] ** 2 == pytest.approx(50.0, rel=1e-14)
    persistence = _ring(DNA_ROD.replace('"50 kT nm"', '"50 nm persistence"'))
    assert persistence.settings["c0"] == pytest.approx(scene.settings["c0"], rel=1e-15)
    in_pn = _ring(DNA_ROD.replace('"2 kT"', f'"{2 * KT * 1e21!r} pN nm"'))
    assert in_pn.torsional_moment == pytest.approx(2.0, rel=1e-12)
    assert rods.loads(_text(DNA_ROD).replace("samples = 51", 'samples = 51\ntolerance = "1e-3 pm"'),
                      "dna.toml").tolerance == pytest.approx(1e-6, rel=1e-12)
    powers = _ring(DNA_ROD, solution='curvature = "0.14666632369700244 nm^-1"')
    assert powers.settings["curvature"] == pytest.approx(scene.settings["curvature"], rel=1e-15)


@pytest.mark.parametrize("field, given, expected", [
    ("length", '"3 kT"', "a length"),
    ("bending", '"50 nm"', "an energy x length"),
    ("twisting", '"86 kT"', "an energy x length"),
    ("torsional_moment", '"3 kT nm"', "an energy"),
    ("torsional_moment", '"3 nm persistence"', "a persistence length gives a stiffness"),
])
def test_a_wrong_dimension_is_refused_naming_the_field_the_value_and_the_dimension(field, given, expected):
    rod = "\n".join(line if not line.startswith(f"{field} =") else f"{field} = {given}" for line in DNA_ROD.splitlines())
    with pytest.raises(SceneError) as raised:
        _ring(rod)
    message = str(raised.value)
    assert f"[rod] {field}" in message and given.strip('"') in message and expected in message, message


def test_a_wrong_curvature_dimension_and_unknown_units_are_refused():
    with pytest.raises(SceneError, match=r"\[solution\] curvature: '1 nm' is a length; expected an inverse length"):
        _ring(DNA_ROD, solution='curvature = "1 nm"')
    with pytest.raises(SceneError, match=r"\[rod\] length: '126 bq_pairs': unknown unit"):
        _ring(DNA_ROD.replace("126 bp", "126 bq_pairs"))
    with pytest.raises(SceneError, match=r"\[rod\] length: '126 __class__': unknown unit"):
        _ring(DNA_ROD.replace("126 bp", "126 __class__"))
    with pytest.raises(SceneError, match=r"\[units\] length: 'kT' is not a length"):
        _ring(DNA_ROD, units_table='length = "kT"\nenergy = "kT"')
    with pytest.raises(SceneError, match=r"\[units\]: missing key 'energy'"):
        _ring(DNA_ROD, units_table='length = "nm"')
    with pytest.raises(SceneError, match=r"\[units\] energy: 'nm\(\)' is not a unit"):
        _ring(DNA_ROD, units_table='length = "nm"\nenergy = "nm()"')


def test_text_outside_the_unit_grammar_never_reaches_pint():
    for text in ("3 __import__('os')", "3 nm; x", "3 (nm)", "3 nm.real", "3 2", "nm 3"):
        assert units.split(text) is None, text
    assert units.split("1/126 turn/bp") == ("1/126", "turn/bp", False)
    assert units.split("50 nm persistence") == ("50", "nm", True)


def test_a_unit_without_a_units_table_is_refused_and_numbers_stay_as_they_were():
    text = (SCENES / "michell.toml").read_text()
    with pytest.raises(SceneError, match=r"\[rod\] torsional_moment: '1.5 kT' has a unit, so the scene needs a \[units\] table"):
        rods.loads(text.replace("torsional_moment = 1.5", 'torsional_moment = "1.5 kT"'), "michell.toml")
    with pytest.raises(SceneError, match=r"\[rod\] twisting: '1.4 kT nm' has a unit"):
        rods.loads(text.replace('twisting = "1.4"', 'twisting = "1.4 kT nm"'), "michell.toml")
    scene = rods.load(SCENES / "michell.toml")
    assert scene.units is None and scene.torsional_moment == 1.5


def test_without_pint_a_scene_with_units_is_refused_naming_the_field_and_the_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pint", None)  # `import pint` raises ImportError
    units._pint_registry.cache_clear()
    try:
        with pytest.raises(SceneError) as raised:
            rods.load(SCENES / "dna-126bp.toml")
    finally:
        units._pint_registry.cache_clear()
    assert "[units] length" in str(raised.value) and "pip install -e ." in str(raised.value)


def test_a_scene_without_units_never_imports_pint():
    code = ("import sys, rods; rods.compute(rods.load('scenes/fig2c.toml'), want=['curvature']); "
            "rods.loads(open('scenes/michell.toml').read(), 'michell.toml'); print('pint' in sys.modules)")
    found = subprocess.run([sys.executable, "-c", code], cwd=SCENES.parent, capture_output=True, text=True, check=True)
    assert found.stdout.strip() == "False"


# the same 126 bp ring (B = 50 kT nm, C = 86 kT nm, M3 = 2 kT) in three unit systems:
# (length unit in m, energy unit in J, its [units] table, its [rod] table)
SYSTEMS = {
    "nm, kT": (1e-9, KT, 'length = "nm"\nenergy = "kT"', DNA_ROD),
    "bp, kT": (BP, KT, 'length = "bp"\nenergy = "kT"',
               'length = 126\nbending = "50 nm persistence"\ntwisting = "86 kT nm"\ntorsional_moment = 2'),
    "m, J": (1.0, 1.0, 'length = "m"\nenergy = "J"',
             f'length = "{126 * BP!r} m"\nbending = "{50 * KT * 1e-9!r} J m"\ntwisting = "{86 * KT * 1e-9!r} J m"\n'
             f'torsional_moment = "{2 * KT!r} J"'),
}


def test_the_dna_ring_in_nm_kt_in_bp_and_in_m_j_gives_one_verdict_and_numbers_scaled_by_their_dimension():
    found = {}
    for name, (length, energy, table, rod) in SYSTEMS.items():
        solution = 'curvature = "1/126 turn/bp"' if name != "bp, kT" else f"curvature = {2 * math.pi / 126!r}"
        summary = rods.compute(_ring(rod, table, solution)).summary
        found[name] = summary, length, energy
    base, base_length, base_energy = found["nm, kT"]
    assert base["closed_stable"] is True and base["units"]["critical_torsional_moment"] == "kT"
    for name, (summary, length, energy) in found.items():
        assert summary["units"]["scene"] == dict(zip(("length", "energy"), name.split(", ")))
        assert (summary["closed_stable"], summary["constrained_index"]) == (base["closed_stable"], base["constrained_index"])
        assert summary["length"] * length == pytest.approx(base["length"] * base_length, rel=1e-12), name
        assert summary["lowest_eigenvalues"] == pytest.approx(base["lowest_eigenvalues"], rel=1e-9), name
        moment = summary["critical_torsional_moment"] * energy
        assert moment == pytest.approx(base["critical_torsional_moment"] * base_energy, rel=1e-10), name
        assert summary["critical_excess_twist_turns"] == pytest.approx(base["critical_excess_twist_turns"], rel=1e-10)
        assert summary["excess_twist_turns"] == pytest.approx(base["excess_twist_turns"], rel=1e-10)
        assert summary["units"]["constants.ring_c0"] == f"{summary['units']['scene']['energy']} / " \
                                                         f"{summary['units']['scene']['length']}"


@pytest.mark.parametrize("radius, bending, twisting", [(1.0, 1.0, 1.4), (7.5, 50.0, 86.0)])
def test_the_critical_excess_twist_is_michells_sqrt_3_b_over_c_whatever_the_length(radius, bending, twisting):
    """M3* = sqrt(3) B / R and twist density M3 / C over L = 2 pi R: sqrt(3) B / C turns."""
    text = (f"[rod]\nlength = {2 * math.pi * radius!r}\nbending = {bending!r}\ntwisting = \"{twisting!r}\"\n"
            f"torsional_moment = 0\n[solution]\nfamily = \"ring\"\ncurvature = {1 / radius!r}\n"
            "[output]\nwant = [\"stability\"]\nsamples = 51\n")
    summary = rods.compute(rods.loads(text, "ring.toml")).summary
    expected = math.sqrt(3) * bending / twisting
    assert abs(summary["critical_excess_twist_turns"] - expected) <= 1e-10 * expected
    assert summary["critical_excess_twist_turns_error"] <= 1e-10 * expected
    assert "units" not in summary  # a scene without units reports none


def test_the_dna_rings_are_stable_untwisted_and_unstable_past_their_critical_excess_twist():
    for name, bp in (("dna-126bp", 126), ("dna-168bp", 168)):
        scene = rods.load(SCENES / f"{name}.toml")
        summary = rods.compute(scene).summary
        assert summary["closed_stable"] is True and summary["excess_twist_turns"] == 0.0
        radius = bp * 0.34 / (2 * math.pi)
        assert summary["critical_torsional_moment"] == pytest.approx(math.sqrt(3) * 50 / radius, rel=1e-10)
        assert summary["critical_excess_twist_turns"] == pytest.approx(math.sqrt(3) * 50 / 86, rel=1e-10)
        assert summary["units"]["critical_torsional_moment"] == "kT" and summary["units"]["length"] == "nm"
        critical = summary["critical_torsional_moment"]
        for factor, stable in ((0.97, True), (1.03, False)) if bp == 126 else ():
            twisted = rods.compute(dataclasses.replace(scene, torsional_moment=factor * critical)).summary
            assert twisted["closed_stable"] is stable, (name, factor)
            # an excess twist of a fraction of a turn: the material frame does not close, the Frenet frame does
            assert twisted["excess_twist_turns"] == pytest.approx(factor * summary["critical_excess_twist_turns"])
            assert twisted["zero_mode_residual"] <= 1e-10


def test_a_sweep_varies_a_field_given_with_a_unit_in_the_scenes_units():
    from simulate.scene.schema import from_document
    from simulate.sweep import grid, parse_vary, study

    the_study = study(SCENES / "dna-126bp.toml", ["rod.torsional_moment=0:15:4"])
    points = grid(the_study.document, the_study.axes, "dna-126bp")
    moments = [from_document(point, "dna-126bp.toml").torsional_moment for _, point in points]
    assert moments == [0.0, 5.0, 10.0, 15.0]  # kT, the scene's energy unit
    with pytest.raises(SceneError, match="not a number"):  # a string that is no quantity is still refused
        document = dict(the_study.document, rod=dict(the_study.document["rod"], twisting="86"))
        grid(document, [parse_vary("rod.twisting=1:2:2")], "dna-126bp")


@given(magnitude=unit_factors(), sign=st.sampled_from([1.0, -1.0]))
@settings(max_examples=60, deadline=None)
def test_any_magnitude_converts_by_the_units_factor_alone_and_keeps_its_dimension_check(magnitude, sign):
    value = sign * magnitude
    assert units.convert("x", f"{value!r} nm", units.LENGTH, ("bp", "kT")) == pytest.approx(value / 0.34, rel=1e-15)
    assert units.convert("x", f"{value!r} pN nm", units.MOMENT, ("nm", "kT")) == pytest.approx(
        value * 1e-21 / KT, rel=1e-13)
    with pytest.raises(SceneError, match="expected a length"):
        units.convert("x", f"{value!r} kT", units.LENGTH, ("nm", "kT"))


def test_a_ring_takes_a_constant_bending_only_without_a0_b0_c0():
    text = (SCENES / "michell.toml").read_text()
    given = rods.loads(text.replace("c0 = 1.0", "").replace('twisting = "1.4"', 'twisting = "1.4"\nbending = 2'),
                       "michell.toml")
    assert given.settings["c0"] == 2.0 and given.bending.text == "1"  # K = 1: c0 = B K^2
    for bending, where, named in (('"2"', "c0 = 1.0", r"'2' and \[solution\] c0 both give the ring's B"),
                                  ('"1 + 0.1*s"', "", r"the ring family takes B\(s\) from \(ring\)")):
        changed = text.replace('twisting = "1.4"', f'twisting = "1.4"\nbending = {bending}')
        with pytest.raises(SceneError, match=r"\[rod\] bending: " + named):
            rods.loads(changed if where else changed.replace("c0 = 1.0", ""), "michell.toml")


def test_replacing_the_units_of_a_loaded_scene_is_refused_since_its_numbers_are_already_converted():
    scene = rods.load(SCENES / "dna-126bp.toml")
    assert scene.length == pytest.approx(42.84) and scene.numbers_in == ("nm", "kT")
    for changes in ({"units": ("m", "J")}, {"units": ("m", "J"), "torsional_moment": "5 kT"}, {"units": None}):
        with pytest.raises(SceneError, match=r"units: changed from length 'nm', energy 'kT' to .*write the scene's "
                                             r"numbers in the new units, or reload"):
            check(dataclasses.replace(scene, **changes))
    same = check(dataclasses.replace(scene, torsional_moment="5 kT"))  # the same units: converted as loaded
    assert same.torsional_moment == 5.0 and same.length == scene.length
    in_metres = rods.loads((SCENES / "dna-126bp.toml").read_text().replace('"nm"', '"m"').replace('"kT"', '"J"', 1),
                           "dna-126bp.toml")  # reloading with the new [units] converts every number
    assert in_metres.length == pytest.approx(126 * BP, rel=1e-14)
    assert in_metres.twisting(0.0) == pytest.approx(86 * KT * 1e-9, rel=1e-12)


@pytest.mark.parametrize("given, message", [
    ("1e400 kT", "the magnitude is not a finite floating-point number"),
    ("1/0 kT", "division by zero in the magnitude"),
    ("1e-400 kT", "the magnitude is too small for a floating-point number .*would silently become 0"),
])
def test_a_magnitude_that_overflows_divides_by_zero_or_underflows_is_a_scene_error_naming_field_and_value(given, message):
    with pytest.raises(SceneError, match=rf"\[rod\] torsional_moment: '{given}': {message}"):
        _ring(DNA_ROD.replace('"2 kT"', f'"{given}"'))
    assert _ring(DNA_ROD.replace('"2 kT"', '"0 kT"')).torsional_moment == 0.0  # an exact zero stays zero


@pytest.mark.parametrize("energy, given, message", [
    ("yJ", "1e308 kT", r"not a finite number in the scene's units \(length in nm, energy in yJ\)"),
    ("YJ", "1e-320 kT", r"too small for a floating-point number in the scene's units .*silently become 0"),
])
def test_a_conversion_that_overflows_or_underflows_is_refused(energy, given, message):
    with pytest.raises(SceneError, match=rf"\[rod\] torsional_moment: '{given}' (is )?{message}"):
        _ring(DNA_ROD.replace('"2 kT"', f'"{given}"'), units_table=f'length = "nm"\nenergy = "{energy}"')


def test_the_command_line_names_a_non_finite_field_and_still_runs_the_other_scenes(tmp_path):
    text = (SCENES / "dna-126bp.toml").read_text()
    (tmp_path / "bad.toml").write_text(text.replace('torsional_moment = "0 kT"', 'torsional_moment = "1/0 kT"'))
    (tmp_path / "good.toml").write_text(text)
    run = subprocess.run([sys.executable, "-m", "rods", "scene", "bad.toml", "good.toml", "--out", "out"],
                         cwd=tmp_path, capture_output=True, text=True)
    assert "Traceback" not in run.stderr and "bad.toml: [rod] torsional_moment: '1/0 kT'" in run.stderr
    assert run.returncode != 0 and (tmp_path / "out" / "good" / "summary.json").exists()


@pytest.mark.parametrize("unit, nanometres", [("\u00b5m", 1000.0), ("\u03bcm", 1000.0), ("\u00c5", 0.1),
                                              ("\u212b", 0.1)])
def test_micro_signs_and_the_angstrom_are_read_as_units(unit, nanometres):
    assert units.convert("x", f"3 {unit}", units.LENGTH, ("nm", "kT")) == pytest.approx(3 * nanometres, rel=1e-14)
    scene = _ring(DNA_ROD, units_table=f'length = "{unit}"\nenergy = "kT"')  # 126 bp = 42.84 nm
    assert scene.length == pytest.approx(42.84 / nanometres, rel=1e-14)


@pytest.mark.parametrize("given, unit", [("1 turn/(126 bp)", "turn/(126 bp)"), ("0.1466663 nm^(-1)", "nm^(-1)")])
def test_a_number_with_a_unit_outside_the_grammar_says_the_unit_is_not_in_the_grammar(given, unit):
    with pytest.raises(SceneError, match=rf"\[solution\] curvature: '{re.escape(given)}': the unit part "
                                         rf"'{re.escape(unit)}' is not in the unit grammar .*no parentheses"):
        _ring(DNA_ROD, solution=f'curvature = "{given}"')
    with pytest.raises(SceneError, match=r"\[rod\] bending: '50 kT \(nm\)' is neither an expression nor a number "
                                         r"with a unit: its unit part 'kT \(nm\)' is not in the unit grammar"):
        _ring(DNA_ROD.replace('"50 kT nm"', '"50 kT (nm)"'))


@pytest.mark.parametrize("given", ["0.1466663 / nm", "0.1466663/nm", "0.1466663 /nm", "0.1466663 nm^-1", "0.1466663 1/nm"])
def test_a_reciprocal_unit_may_start_with_a_slash(given):
    assert units.convert("x", given, units.CURVATURE, ("nm", "kT")) == pytest.approx(0.1466663, rel=1e-15)
    assert units.convert("x", given, units.CURVATURE, ("bp", "kT")) == pytest.approx(0.1466663 * 0.34, rel=1e-14)


def test_initial_position_entries_may_be_lengths_with_a_unit():
    scene = _ring(DNA_ROD, solution='curvature = "1/126 turn/bp"\ninitial_position = ["4 nm", 0, "10 \u00c5"]')
    assert scene.initial_position == pytest.approx((4.0, 0.0, 1.0), rel=1e-14)
    with pytest.raises(SceneError, match=r"initial_position: '4 kT' is an energy"):
        _ring(DNA_ROD, solution='curvature = "1/126 turn/bp"\ninitial_position = ["4 kT", 0, 0]')


def test_an_unknown_vary_lists_the_fields_written_with_a_unit():
    from simulate.sweep import grid, study

    the_study = study(SCENES / "dna-126bp.toml", ["rod.samples=3"])
    with pytest.raises(SceneError, match="no such number in the scene") as refused:
        grid(the_study.document, the_study.axes, "dna-126bp")
    listed = str(refused.value).partition("its numbers: ")[2].split(", ")
    assert {"rod.torsional_moment", "rod.length", "rod.bending", "rod.twisting", "solution.curvature",
            "output.samples"} <= set(listed)


def test_the_readme_units_example_loads_verbatim():
    readme = (SCENES.parent / "README.md").read_text()
    section = readme.partition("## Physical units\n")[2].partition("\n## ")[0]
    blocks = re.findall(r"```toml\n(.*?)```", section, re.S)
    assert blocks
    for block in blocks:
        scene = rods.loads(block, "readme.toml")
        assert scene.length == pytest.approx(42.84) and scene.want == ("stability",)


COUNTS = {"samples", "constrained_index", "constrained_index_at_least", "constrained_index_by_monodromy", "fourier_modes"}  # numbers without a unit


@pytest.mark.parametrize("text", [
    _text(DNA_ROD).replace('want = ["stability"]', 'want = ["curvature", "centerline", "force", "residual", "stability"]'),
    "[units]\nlength = \"nm\"\nenergy = \"kT\"\n[rod]\nlength = \"30 nm\"\nbending = \"50 kT nm\"\ntwisting = \"86 kT nm\"\n"
    "torsional_moment = \"0.5 kT\"\n[solution]\nfamily = \"generalized-helix\"\ninitial_curvature = \"0.05 / nm\"\n"
    "[output]\nwant = [\"curvature\", \"torsion\", \"centerline\", \"force\", \"residual\", \"stability\"]\nsamples = 31\n",
], ids=["ring", "open helix"])
def test_every_number_a_summary_reports_has_its_unit_in_the_units_record(text):
    summary = rods.compute(rods.loads(text, "dna.toml")).summary
    record = summary["units"]
    numbers = {key for key, value in summary.items() if key not in COUNTS and not isinstance(value, bool)
               and (isinstance(value, (int, float)) or isinstance(value, list) and value and isinstance(value[0], float))}
    numbers |= {f"constants.{key}" for key in summary["constants"]}
    assert numbers and not numbers - set(record), numbers - set(record)
    assert "error_estimate" in record["computed"] and "residual" in record["tables"]


def test_the_ring_figure_names_the_scenes_units(monkeypatch):
    from simulate.output import figures

    drawn = []
    monkeypatch.setattr(figures, "_png", lambda fig: drawn.append(fig) or b"")
    scene = rods.loads(_text(DNA_ROD).replace('want = ["stability"]', 'want = ["stability", "figure"]'), "dna.toml")
    rods.compute(scene)
    ring = [fig for fig in drawn if fig._suptitle is not None and "critical torsional moment" in fig._suptitle.get_text()]
    left, right = ring[0].axes
    assert left.get_xlabel() == "torsional moment $M_3$ (kT)" and right.get_xlabel() == "x (nm)"
    assert any(text.get_text().endswith(" kT") for text in left.get_legend().get_texts())
    assert ring[0]._suptitle.get_text().endswith(" kT")


def test_the_plan_names_the_scenes_units():
    from simulate.plan import describe

    lines = describe(rods.load(SCENES / "dna-126bp.toml")).splitlines()
    assert "L = 42.84 nm" in lines[0] and "tolerance 1e-10 nm" in lines[0]
    assert lines[1] == "  units: lengths in nm, energies in kT (B and C in kT nm, M3 in kT)"
    assert "units" not in describe(rods.load(SCENES / "michell.toml"))


@pytest.mark.parametrize("length_unit", ["pm", "fm"])
def test_the_dna_ring_in_picometres_or_femtometres_has_the_same_critical_excess_twist_and_material_frame(length_unit):
    """The first meshes are set in the scene's own length unit (families.length_unit): 126 bp written as
    42840 pm or 4.284e7 fm is integrated as in nm (in fm the twist angle's first mesh was above the node
    budget when panels had a fixed length in scene units)."""
    text = (SCENES / "dna-126bp.toml").read_text().replace('want = ["stability"]', 'want = ["stability", "material-frame"]')
    assert 'length = "nm"' in text and "material-frame" in text
    ours, theirs = (rods.compute(rods.loads(text.replace('length = "nm"', f'length = "{unit}"'), "dna-126bp.toml"))
                    for unit in ("nm", length_unit))
    scale = {"pm": 1e3, "fm": 1e6}[length_unit]
    assert theirs.summary["length"] == pytest.approx(scale * ours.summary["length"], rel=1e-14)
    assert theirs.summary["closed_stable"] is True and theirs.summary["warnings"] == ours.summary["warnings"] == []
    twist = [run.summary["critical_excess_twist_turns"] for run in (ours, theirs)]
    assert abs(twist[0] - twist[1]) <= sum(run.summary["critical_excess_twist_turns_error"] for run in (ours, theirs))
    # the directors are dimensionless; xi is exactly 0 here (M3 = 0), so they differ by the Frenet frames'
    # errors and by the turning angle K s (up to one turn), which the conversion of K and s moves by a few roundings
    frame_error = sum(run.summary["computed"]["frenet-frame"]["error_estimate"] for run in (ours, theirs))
    converted = 8 * numpy.finfo(float).eps * 2 * math.pi
    assert numpy.max(numpy.abs(ours["material-frame"] - theirs["material-frame"])) <= frame_error + converted
    assert theirs.summary["computed"]["twist-angle"]["evaluations"] == ours.summary["computed"]["twist-angle"]["evaluations"]


def test_an_inhomogeneous_ring_gives_one_critical_moment_in_nm_bp_and_pm():
    """(ring): B = a0 cos Ks + b0 sin Ks + c0 / K^2, so a0 and b0 are stiffnesses (energy x length) and
    c0 = B K^2 an energy per length; each converted by its own dimension, the rod is one rod in any units."""
    def critical(length_unit, a0, b0, c0):
        text = (f'[units]\nlength = "{length_unit}"\nenergy = "kT"\n[rod]\nlength = "126 bp"\ntwisting = "86 kT nm"\n'
                f'torsional_moment = "10 kT"\n[solution]\nfamily = "ring"\ncurvature = "1/126 turn/bp"\n'
                f'a0 = "{a0}"\nb0 = "{b0}"\nc0 = "{c0}"\n[output]\nwant = ["stability"]\nsamples = 51\n')
        summary = rods.compute(rods.loads(text, "ring.toml")).summary
        return summary["critical_torsional_moment"], summary["critical_torsional_moment_error"], summary["lowest_eigenvalues"]
    radius = 126 * 0.34 / (2 * math.pi)
    c0 = 50 / radius ** 2  # the homogeneous part, B = 50 kT nm
    base = critical("nm", "9 kT nm", "2 kT nm", f"{c0!r} kT/nm")
    homogeneous = critical("nm", "0 kT nm", "0 kT nm", f"{c0!r} kT/nm")[0]
    assert base[0] < homogeneous - 1e-6  # the a0, b0 part moves it
    for unit in ("bp", "pm"):
        found = critical(unit, "9 kT nm", "2 kT nm", f"{c0!r} kT/nm")
        assert abs(found[0] - base[0]) <= found[1] + base[1], unit
        assert found[2] == pytest.approx(base[2], rel=1e-9), unit
    with pytest.raises(SceneError, match=r"a0: '9 kT/nm' is an energy / length; expected an energy x length"):
        critical("nm", "9 kT/nm", "2 kT nm", f"{c0!r} kT/nm")
