"""Enclosures over many pieces at once, and the features they find where the scan's samples cannot see."""
import numpy
import pytest

from simulate.scene import features, variation
from simulate.scene.errors import SceneError
from simulate.scene.expressions import Profile, parse
from simulate.scene.piece_intervals import compile_pieces

FORMULAS = ["1 + 0.1*sin(0.04*s + 2)", "1 + 0.5*exp(-((s - 65)/0.002)**2)", "2 + sin(s)**3 - cos(3*s)**2",
            "sqrt(1 + s)/(2 + tanh(s - 3))", "1/(1 + s)**3 + tan(s/100) + pi*s", "1 + abs(s - 3) + log(1 + s**2) + cosh(s/10)"]


def _profile(text):
    return Profile(parse(text, {}, "test"), text, "test")


@pytest.mark.parametrize("text", FORMULAS)
@pytest.mark.parametrize("order", [0, 1, 2])
def test_the_enclosure_of_each_piece_holds_every_value_sampled_in_it(text, order):
    profile = _profile(text)
    rng = numpy.random.default_rng(order)
    a = rng.uniform(0.0, 100.0, 500)
    b = a + 10.0 ** rng.uniform(-6, 1.5, 500)
    low, high = (numpy.broadcast_to(end, a.shape) for end in compile_pieces(profile._tree(order))(a, b))
    values = profile(a[:, None] + (b - a)[:, None] * numpy.linspace(0.0, 1.0, 41), order)
    bounded = numpy.isfinite(low) & numpy.isfinite(high)
    assert bounded.mean() > 0.9  # unbounded only where a kink (abs) lies in the piece
    assert numpy.all(values[bounded] >= low[bounded, None]) and numpy.all(values[bounded] <= high[bounded, None])


def _edges(text, length=130.0):
    fine = features._fine_spacing(length)
    return variation.edges(_profile(text), length, 1.0, fine, features.COARSENING * fine, 8.0)


@pytest.mark.parametrize("width, height", [(1e-4, 0.5), (0.003, -0.3), (0.002, 0.02), (0.01, -0.9)])
@pytest.mark.parametrize("centre", [61.74527816144028, 65.0, 64.99 + 0.0001 * numpy.pi])
def test_a_bump_or_dip_narrower_than_the_scan_is_found_by_enclosures_wherever_it_sits(width, height, centre):
    """Edges within the feature's width of its centre, graded out from it; on either grid or off both."""
    edges = _edges(f"1 + {height!r}*exp(-((s - {centre!r})/{width!r})**2)")
    near = numpy.sort(numpy.abs(edges - centre))
    assert near.size and near[0] < width and numpy.sum(near < width) >= 2
    assert near[-1] > 2.0  # graded out to panels of length units


@pytest.mark.parametrize("text", ["1 + 0.1*sin(0.04*s + 2)", "1 + 0.4*sin(0.628*s)", "1 - 0.6*exp(-(s - 10)**2)",
                                  "1 + 0.3*cos(0.5*s)", "1 + 0.5*exp(-((s - 65)/0.2)**2)", "1 + 0.007*s", "1.5"])
def test_a_profile_the_scan_sees_asks_for_no_edges(text):
    assert _edges(text).size == 0


def test_a_fast_oscillation_is_left_to_the_mesh_in_few_pieces(monkeypatch):
    """An oscillation is no feature: its stretches of narrow failing pieces are not refined, even at L = 10^4."""
    counted = []
    accepted = variation._accepted
    monkeypatch.setattr(variation, "_accepted", lambda *args: counted.append(args[4].size) or accepted(*args))
    assert _edges("1 + 0.1*sin(50*s)", 1e4).size == 0
    assert sum(counted) < 40_000


def test_a_feature_too_narrow_for_float64_or_the_budget_is_refused_by_name(monkeypatch):
    with pytest.raises(SceneError, match=r"B varies on a scale below .* near s = 65\b.* in float64"):
        _edges("1 + 0.5*exp(-((s - 65)/1e-13)**2)")
    monkeypatch.setattr(variation, "MAX_PIECES", 20)
    monkeypatch.setattr(variation, "PRUNE", 1e3)  # the budget on a long rod, 2 SPLIT L / (PRUNE u), below 20 ...
    monkeypatch.setattr(variation, "STRETCH", 1e9)  # ... and no stretch pruned
    with pytest.raises(SceneError, match=r"'1 \+ 0.5\*exp.*B varies on a scale below .* within 20 pieces"):
        _edges("1 + 0.5*exp(-((s - 65.123)/1e-4)**2)")
    # a low bump whose slope the pieces still fail at the budget's end is refused too (only what B can hide is
    # kept and said, test_where_the_budget_ends_...)
    with pytest.raises(SceneError, match=r"'1 \+ 0.003\*exp.*B varies on a scale below .* within 20 pieces"):
        _edges("1 + 0.003*exp(-((s - 65.123)/0.01)**2)")


def test_the_flank_of_a_bump_is_no_feature_of_width_zero_and_grading_is_bounded():
    """The scan once refined a flank sample to where B is its typical value and graded from a width of 0."""
    profile = _profile("1 + 0.5*exp(-((s - 61.74527816144028)/0.002)**2)")
    assert all(width > 0 for _, width in features.features(profile, 130.0))
    assert len(features._graded(1.0, 0.0, 8.0)) <= 2 * features.MAX_GRADINGS + 3
    edges = features.breakpoints(profile, 130.0)
    assert len(edges) < features.MAX_BREAKPOINTS and numpy.min(numpy.abs(numpy.array(edges) - 61.74527816144028)) < 0.002


def test_the_twisting_stiffness_is_enclosed_alike_and_named_when_refused():
    """C's narrow dips give the stability's twist integral its edges too (compute.py asks breakpoints for C)."""
    import rods
    from bench.problems import SCENES

    scene = rods.load(SCENES / "fig2c.toml")
    twisting = Profile(parse("1 - 0.4*exp(-((s - 33.3)/0.001)**2)", {}, "scene fig2c.toml: [rod] twisting"),
                       "1 - 0.4*exp(-((s - 33.3)/0.001)**2)", "scene fig2c.toml: [rod] twisting", orders=2, symbol="C")
    edges = numpy.array(features.breakpoints(twisting, scene.length))
    assert numpy.sum(numpy.abs(edges - 33.3) < 0.001) >= 2
    thin = Profile(parse("1 - 0.4*exp(-((s - 33)/1e-13)**2)", {}, "here"), "thin", "scene x: [rod] twisting", orders=2, symbol="C")
    with pytest.raises(SceneError, match=r"\[rod\] twisting.*C varies on a scale below"):
        features.breakpoints(thin, scene.length)


def test_a_low_narrow_bump_below_the_slope_test_is_cut_down_by_what_it_can_hide():
    """a = 5e-5 at w = 0.009 passes the slope test (B' times the coarse spacing below B / 16) but can move x by
    1.5e-6: what B can hide there (hidden.deviation) cuts it down to pieces within its width, graded out."""
    centre = 62.772663127607196
    profile = _profile(f"1 - 5e-05*exp(-((s - {centre!r})/0.009)**2)")
    fine = features._fine_spacing(130.0)
    a, b, (effect, unresolved) = variation.resolved_pieces(profile, 130.0, 1.0, features.COARSENING * fine, fine)
    assert unresolved is None and 0 < effect <= variation.HIDDEN * 2 * (130.0 + a.size)
    near = numpy.sort(numpy.abs(_edges(profile.text) - centre))
    assert numpy.sum(near < 0.009) >= 2


def test_where_the_budget_ends_on_what_b_can_hide_the_centerline_says_it_and_carries_it(monkeypatch):
    """The budget cut short (MAX_PIECES 40, none from the rod's length): the scene runs, its estimate raised by the
    effect of what could not be excluded, and warned, naming B, the place and the share of B."""
    import dataclasses

    import rods
    from bench.problems import SCENES
    from simulate.scene.schema import check

    monkeypatch.setattr(variation, "MAX_PIECES", 40)
    monkeypatch.setattr(variation, "PRUNE", 1e3)
    monkeypatch.setattr(variation, "STRETCH", 1e9)  # no stretch pruned
    centre = 62.772663127607196
    scene = rods.load(SCENES / "fig2c.toml")
    scene = check(dataclasses.replace(scene, want=("centerline",), bending=f"1 - 5e-05*exp(-((s - {centre!r})/0.009)**2)"))
    result = rods.compute(scene)
    warned = [w for w in result.summary["warnings"] if w.startswith("centerline")]
    assert len(warned) == 1 and "B is not resolved by its enclosures near s = 62.7" in warned[0], warned
    effect, unresolved = variation.hidden_effect(scene.bending, scene.length, 1.0)
    assert unresolved is not None and abs(unresolved[0] - centre) < 1.0
    assert result.summary["computed"]["centerline"]["error_estimate"] >= 0.22 * effect * scene.length
