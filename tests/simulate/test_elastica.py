"""The elastica family against Euler's closed form, and inverse design round trips."""
import math
from pathlib import Path

import mpmath
import numpy
import pytest

import rods
from rods.cli import main
from simulate.compute import validate
from simulate.solvers.elastica import forward
from simulate.scene.errors import SceneError

SCENES = Path(__file__).resolve().parents[2] / "scenes"
ELASTICA = """
[rod]
length = {length}
bending = "{bending}"

[solution]
family = "elastica"
initial_curvature = {k0}
{force}

[output]
want = ["curvature", "centerline", "force", "residual"]
samples = 401
tolerance = 1e-10
"""


def _elastica(length=20, bending="1", k0=0.8, force="force = [-0.5, 0.0]"):
    return rods.loads(ELASTICA.format(length=length, bending=bending, k0=k0, force=force), "elastica.toml")


def test_uniform_b_is_eulers_elastica_in_jacobi_elliptic_functions():
    """B theta'' = -P sin(theta), theta(0) = 0, theta'(0) = k0: sin(theta/2) = k sn(lambda s | k^2), k = k0 / (2 lambda)."""
    result = rods.compute(_elastica())
    P, k0 = 0.5, 0.8
    lam = math.sqrt(P)
    k = k0 / (2 * lam)
    theta = lambda x: 2 * mpmath.asin(k * mpmath.ellipfun("sn", lam * x, m=k * k))
    exact_curvature = [float(2 * k * lam * mpmath.ellipfun("cn", lam * x, m=k * k)) for x in result.s]
    assert numpy.max(numpy.abs(result["curvature"] - exact_curvature)) < 1e-9
    with mpmath.workdps(25):
        along = float(mpmath.quad(lambda x: mpmath.cos(theta(x)), numpy.linspace(0, 20, 9).tolist()))
        across = float(mpmath.quad(lambda x: mpmath.sin(theta(x)), numpy.linspace(0, 20, 9).tolist()))
    end = result["centerline"][-1]  # the start's tangent is +y, its normal -x (the canonical planar frame)
    error = math.hypot(end[1] - along, -end[0] - across)
    estimate = result.summary["computed"]["centerline"]["error_estimate"]
    assert error <= estimate <= 1e-10


def test_initial_curvature_derivatives_give_the_same_rod_as_the_force_they_imply():
    by_force = rods.compute(_elastica(bending="1 + 0.3*sin(0.2*s)", force="force = [0.2, -0.1]"))
    # F . n = -(B k_F)'(0) and F . t = (B k_F)''(0) / k_F(0): here B(0) = 1, B'(0) = 0.06, B''(0) = 0
    k0, b1 = 0.8, 0.06
    k1 = (0.1 - b1 * k0)  # -(B'k + B k') = F . n = -0.1
    k2 = (0.2 * k0 - 2 * b1 * k1)  # B''k + 2B'k' + B k'' = k0 F . t
    by_rates = rods.compute(_elastica(bending="1 + 0.3*sin(0.2*s)", force=f"initial_curvature_d1 = {k1!r}\ninitial_curvature_d2 = {k2!r}"))
    assert numpy.max(numpy.abs(by_force["centerline"] - by_rates["centerline"])) < 1e-9


def test_an_inhomogeneous_elastica_holds_the_full_equations_and_a_constant_force():
    summary = rods.compute(rods.load(SCENES / "elastica.toml")).summary
    assert summary["residual_max"] < 1e-12  # (dif_1)-(dif_3) with the family's derivatives
    assert summary["force_magnitude_spread"] < 1e-12 and summary["constants"]["moment_balance_residual"] < 1e-9
    assert summary["computed"]["centerline"]["error_estimate"] <= 1e-10


def test_the_elastica_refuses_a_torsional_moment_and_a_half_given_start():
    text = ELASTICA.format(length=5, bending="1", k0=0.5, force="force = [0.1, 0]")
    with pytest.raises(SceneError, match="M3 = 0"):
        rods.loads(text.replace('bending = "1"', 'bending = "1"\ntorsional_moment = 0.1'), "e.toml")
    with pytest.raises(SceneError, match="either force"):
        rods.loads(text.replace("force = [0.1, 0]", "initial_curvature_d1 = 0.1"), "e.toml")
    with pytest.raises(SceneError, match=r"\[F . t, F . n\]"):
        rods.loads(text.replace("force = [0.1, 0]", "force = [0.1]"), "e.toml")


def _design(name, member="member = \"uniform\"", target='target_curvature = "0.3 + 0.1*cos(2*pi*s/10.5)"', length=40):
    text = f"""
[rod]
length = {length}

[solution]
family = "design"
{target}
{member}

[output]
want = ["stiffness", "centerline"]
samples = 801
tolerance = 1e-10
"""
    return rods.loads(text, f"{name}.toml")


@pytest.mark.parametrize("member", ['member = "uniform"', 'member = "initial"\nB0 = 1.2\nB0_d1 = 0.002\nB0_d2 = 0.1'])
def test_the_designed_stiffness_fed_forward_reproduces_the_target_curve(member):
    scene = _design("round", member)
    result = rods.compute(scene)
    fields = validate(scene)[1]
    constants = result.summary["constants"]
    k0 = float(fields.curvature(numpy.array([0.0]))[0])
    path = forward(fields.bending, k0, constants["force_x"], constants["force_y"], scene.length, 1e-11, 801)
    along, across = path.position(result.s)
    target = result["centerline"]
    x0 = 1 / k0
    assert numpy.max(numpy.hypot(target[:, 1] - along, (x0 - target[:, 0]) - across)) < 1e-8
    assert numpy.max(numpy.abs(path.moment(result.s) / fields.bending(result.s) - result["stiffness"][:, 1])) < 1e-8
    if "initial" in member:
        at0 = numpy.array([0.0])
        assert [float(fields.bending(at0, k)[0]) for k in range(3)] == pytest.approx([1.2, 0.002, 0.1], rel=1e-9, abs=1e-12)


def test_a_member_that_is_not_positive_is_refused_with_the_member_that_always_is():
    scene = _design("negative", 'member = "initial"\nB0 = 0.2\nB0_d1 = -0.3\nB0_d2 = 0')
    with pytest.raises(SceneError, match=r"member.*not positive: B = .* at s = .*B = v0 / k_F, is positive"):
        rods.compute(scene)


def test_a_target_that_is_not_positive_is_refused():
    with pytest.raises(SceneError, match="target_curvature"):
        rods.compute(_design("bent", target='target_curvature = "0.1*cos(s)"'))


def test_a_csv_target_is_fitted_and_gives_the_expression_design(tmp_path):
    s = numpy.linspace(0, 40, 401)
    kF = 0.3 + 0.1 * numpy.cos(2 * numpy.pi * s / 10.5)
    csv = tmp_path / "target.csv"
    csv.write_text("s,kF\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(s, kF)))
    result = rods.compute(rods.loads(_scene_text(40), tmp_path / "csv.toml"))
    assert result.summary["constants"]["fit_residual"] < 1e-8
    expression = rods.compute(_design("expr"))
    assert numpy.max(numpy.abs(result["stiffness"][:, 0] - expression["stiffness"][:, 0])) < 1e-6


def _scene_text(length):
    return f"""
[rod]
length = {length!r}

[solution]
family = "design"
target_csv = "target.csv"

[output]
want = ["stiffness", "centerline"]
samples = 801
tolerance = 1e-10
"""


def test_a_csv_target_is_read_as_data_and_checked(tmp_path):
    scene_text = _scene_text(40)
    for content, message in (("s,kF\n0,1\n1,x\n", "row 2"), ("a,b\n0,1\n", "header must be s,kF"),
                             ("s,kF\n" + "".join(f"{k},0.3\n" for k in range(9)), "not the rod"),
                             ("s,kF\n0,1\n", "at least 8")):
        (tmp_path / "target.csv").write_text(content)
        with pytest.raises(SceneError, match=message):
            rods.loads(scene_text, tmp_path / "bad.toml")


def test_rods_design_runs_the_shipped_designs_and_refuses_other_families(tmp_path, capsys):
    assert main(["design", str(SCENES / "inverse-ring-defects.toml"), "--out", str(tmp_path)]) == 0
    header = (tmp_path / "inverse-ring-defects" / "stiffness.csv").read_text().splitlines()[0]
    assert header == "s,B,kF"
    assert (tmp_path / "inverse-ring-defects" / "figure.png").read_bytes().startswith(b"\x89PNG")
    assert main(["design", str(SCENES / "fig1.toml"), "--out", str(tmp_path)]) == 3
    assert "rods design runs family" in capsys.readouterr().err


def test_the_ring_with_bumps_is_designed_with_stiffness_drops_at_the_bumps():
    result = rods.compute(rods.load(SCENES / "inverse-ring-defects.toml"))
    B, kF = result["stiffness"][:, 0], result["stiffness"][:, 1]
    assert result.summary["closure_gap"] < 1e-10
    bumps = [0, 400, 800]  # s = 0, L/3, 2L/3 of 1201 samples: the three curvature maxima
    assert numpy.allclose(kF[bumps], kF.max(), rtol=1e-12) and numpy.allclose(B[bumps], B.min(), rtol=1e-3)
    assert numpy.corrcoef(B, kF)[0, 1] < -0.99  # softer where the ring bends more


HELIX = """
[rod]
length = 40
torsional_moment = 0.05

[solution]
family = "design"
target_torsion = "{torsion}"
lancret_ratio = 2
{branch}

[output]
want = ["stiffness", "force", "residual"]
samples = 401
"""


def test_a_free_standing_helix_design_is_b_equal_m3_over_tau():
    scene = rods.loads(HELIX.format(torsion="0.05/(1 + 0.007*s)", branch=""), "free.toml")
    result = rods.compute(scene)
    assert numpy.max(numpy.abs(result["stiffness"][:, 0] - (1 + 0.007 * result.s))) < 1e-14
    assert result.summary["force_max"] < 1e-15 and result.summary["residual_max"] < 1e-15


def test_the_lancret_design_recovers_the_branch_it_came_from():
    scene = rods.load(SCENES / "inverse-helix.toml")
    result = rods.compute(scene, want=["stiffness", "force", "residual"])
    constants = result.summary["constants"]
    assert constants["energy"] == pytest.approx(1e-6, rel=1e-9) and abs(constants["D"]) < 1e-15
    original = validate(rods.load(SCENES / "lancret-nonfree.toml"))[1]
    assert numpy.max(numpy.abs(result["stiffness"][:, 0] - original.bending(result.s))) < 1e-12
    assert result.summary["residual_max"] < 1e-14
    assert result.summary["force_max"] == pytest.approx(math.sqrt(2 * 1e-6 * 4), rel=1e-9)  # |F|^2 = 2 E beta^2


def test_a_torsion_off_the_lancret_family_is_refused_and_the_free_branch_named():
    text = HELIX.format(torsion="0.05*(1 + 0.1*sin(s))", branch='branch = "lancret"\nlambda = 3e5')
    with pytest.raises(SceneError, match="not on the Lancret family.*branch = 'free'"):
        rods.compute(rods.loads(text, "off.toml"))


@pytest.mark.parametrize("change, message", [
    (("lancret_ratio = 2\n", ""), "needs lancret_ratio"),
    (("{branch}", 'branch = "lancert"'), "did you mean 'lancret'"),
    (("{branch}", "lambda = 3"), "belongs to branch = 'lancret'"),
    (("{branch}", 'branch = "lancret"'), "needs lambda"),
    (("{branch}", 'member = "uniform"'), "belongs to a planar design"),
    (("torsional_moment = 0.05", "torsional_moment = -0.05"), "M3 must be positive"),
])
def test_helix_designs_name_what_is_missing_or_misplaced(change, message):
    text = HELIX.replace(*change).format(torsion="0.05", branch="")
    with pytest.raises(SceneError, match=message):
        rods.loads(text, "bad.toml")


def _euler_position(points, push, k0):
    """Euler's elastica B = 1, theta'' = -P sin(theta), theta(0) = 0, theta'(0) = k0 < 2 sqrt(P), in closed form:
    along = 2 E(am(lambda s) | m) / lambda - s, across = 2 k (1 - cn(lambda s | m)) / lambda (lambda = sqrt(P), m = k^2)."""
    lam = mpmath.sqrt(mpmath.mpf(push))
    k = mpmath.mpf(k0) / (2 * lam)
    m, quarter = k * k, mpmath.ellipk(k * k)
    out = []
    for point in points:
        u = lam * mpmath.mpf(point)
        turns = mpmath.nint(u / (2 * quarter))
        rest = u - 2 * quarter * turns
        amplitude = mpmath.atan2(mpmath.ellipfun("sn", rest, m=m), mpmath.ellipfun("cn", rest, m=m)) + turns * mpmath.pi
        out.append((2 * mpmath.ellipe(amplitude, m) / lam - mpmath.mpf(point),
                    2 * k * (1 - mpmath.ellipfun("cn", u, m=m)) / lam))
    return out


def _true_error(result, push, k0):
    with mpmath.workdps(30):
        exact = numpy.array([[float(a), float(b)] for a, b in _euler_position(result.s, push, k0)])
    points = result["centerline"]  # the start's tangent is +y, its normal -x
    return float(numpy.max(numpy.abs(numpy.column_stack([points[:, 1], -points[:, 0]]) - exact)))


SEPARATRIX = [0.5, 0.99, 0.9999, 0.99992]  # m = k^2, the elliptic parameter; m -> 1 is the separatrix


@pytest.mark.parametrize("tolerance", [1e-10, 1e-6])
@pytest.mark.parametrize("m", SEPARATRIX)
def test_the_elastica_estimate_bounds_the_error_up_to_the_separatrix(m, tolerance):
    """Truncation and rounding (with its conditioning, which grows towards the separatrix) both counted:
    at least the true error over every sample, at most 4 times it; a missed tolerance is warned."""
    push = 0.5
    k0 = 2 * math.sqrt(m * push)
    scene = rods.loads(ELASTICA.format(length=20, bending="1", k0=repr(k0), force=f"force = [{-push}, 0.0]")
                       .replace("tolerance = 1e-10", f"tolerance = {tolerance!r}"), "euler.toml")
    result = rods.compute(scene, want=["centerline"])
    estimate = result.summary["computed"]["centerline"]["error_estimate"]
    error = _true_error(result, push, k0)
    assert error <= estimate <= 4 * error, (error, estimate)
    assert bool(result.summary["warnings"]) == (estimate > tolerance)


def test_the_elastica_from_curvature_derivatives_bounds_its_error_near_the_separatrix():
    """k_F'(0) = 0, k_F''(0) = -P k_F(0) imply F = (-P, 0) up to the rounding of P k_F(0) / k_F(0)."""
    k0 = 2 * math.sqrt(0.99992 * 0.5)
    k2 = -0.5 * k0
    scene = rods.loads(ELASTICA.format(length=20, bending="1", k0=repr(k0),
                                       force=f"initial_curvature_d1 = 0.0\ninitial_curvature_d2 = {k2!r}"), "euler.toml")
    result = rods.compute(scene, want=["centerline"])
    estimate = result.summary["computed"]["centerline"]["error_estimate"]
    with mpmath.workdps(30):
        push = -mpmath.mpf(k2) / mpmath.mpf(k0)  # the force the scene states, exactly
    error = _true_error(result, push, k0)
    assert error <= estimate <= 4 * error, (error, estimate)


def test_without_extended_precision_the_elastica_estimate_still_bounds_the_error(monkeypatch):
    """The one-way rounding model is a bound (loose near the separatrix), never below the error."""
    from simulate.solvers import elastica

    monkeypatch.setattr(elastica, "EXTENDED", False)
    for m in (0.5, 0.99992):
        k0 = 2 * math.sqrt(m * 0.5)
        result = rods.compute(_elastica(k0=repr(k0)), want=["centerline"])
        error = _true_error(result, 0.5, k0)
        assert error <= result.summary["computed"]["centerline"]["error_estimate"] <= 1e4 * error, m


@pytest.mark.parametrize("m", [0.5, 0.99])
def test_the_elastica_between_its_nodes_follows_the_closed_form(m):
    """The Hermite interpolant between nodes (angle, moment, position at the midpoints and at quarter points)
    against Euler's solution: within the node error estimate, as on the nodes."""
    push, length = 0.5, 20.0
    k0 = 2 * math.sqrt(m * push)
    path = forward(lambda x, order=0: numpy.ones_like(numpy.asarray(x, dtype=float)), k0, -push, 0.0, length, 1e-10, 41)
    h = path.nodes[1] - path.nodes[0]
    between = numpy.concatenate([path.nodes[:-1] + h / 4, path.nodes[:-1] + h / 2, path.nodes[:-1] + 0.7 * h])[::37]
    lam, k = math.sqrt(push), k0 / (2 * math.sqrt(push))
    with mpmath.workdps(30):
        sn = [mpmath.ellipfun("sn", lam * x, m=k * k) for x in between]
        cn = [mpmath.ellipfun("cn", lam * x, m=k * k) for x in between]
        angle = numpy.array([float(2 * mpmath.asin(k * v)) for v in sn])
        moment = numpy.array([float(2 * k * lam * c) for c in cn])  # B theta' = 2 k lambda cn
        exact = numpy.array([[float(a), float(b)] for a, b in _euler_position(between, push, k0)])
    along, across = path.position(between)
    assert numpy.max(numpy.abs(numpy.column_stack([along, across]) - exact)) <= path.error
    # the angle and moment are one and two derivatives from the position: h^-1 and h^-2 of its error
    assert numpy.max(numpy.abs(path.angle(between) - angle)) <= 10 * path.error / h
    assert numpy.max(numpy.abs(path.moment(between) - moment)) <= 10 * path.error / h ** 2


def _noisy_target(tmp_path, noise, seed=0):
    s = numpy.linspace(0, 40, 401)
    kF = 0.3 + 0.1 * numpy.cos(2 * numpy.pi * s / 10.5) + noise * numpy.random.default_rng(seed).standard_normal(s.size)
    (tmp_path / "target.csv").write_text("s,kF\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(s, kF)))
    return rods.loads(_scene_text(40), tmp_path / "noisy.toml")


@pytest.mark.parametrize("noise", [0.0, 1e-15, 1e-9, 1e-3])
def test_a_fit_meets_its_tolerance_or_says_the_noise_level_it_was_fitted_to(tmp_path, noise):
    """The fit's residual against its tolerance (tolerance / L^2, a curvature): met, or the samples' noise
    level estimated, reported and warned about; never a fit passed off as within a tolerance it misses."""
    scene = _noisy_target(tmp_path, noise)
    tolerance = 1e-10 / 40 ** 2
    summary = rods.compute(scene).summary
    constants = summary["constants"]
    assert constants["fit_tolerance"] == pytest.approx(tolerance)
    if noise * 4 < tolerance:  # the noise (four standard deviations) is inside the tolerance
        assert constants["fit_residual"] <= constants["fit_tolerance"] and "fit_noise" not in constants
        assert not any(w.startswith("target_csv") for w in summary["warnings"])
    else:
        assert constants["fit_residual"] > constants["fit_tolerance"]
        assert 0.5 * noise < constants["fit_noise"] < 2 * noise  # the standard deviation drawn, estimated
        assert any(w.startswith("target_csv") and f"{constants['fit_noise']:.3g}" in w for w in summary["warnings"])
