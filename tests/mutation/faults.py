"""Planted faults: each one plausible, each one a single textual change, each guarded by named checks.

`regenerate`: after the change, generated/ is rewritten by `rods derive` (a developer who regenerates
after editing a step), so that the fault is judged by the checks and tests, not by the staleness
check. `guards`: pytest targets (or a rods command) that must fail on the fault.
"""
from dataclasses import dataclass


@dataclass(frozen=True)
class Fault:
    id: str
    description: str
    path: str
    old: str
    new: str
    guards: tuple
    regenerate: bool = False


JUDGES = "tests/checks/test_judges_fail.py"
SOLUTIONS = "tests/checks/test_solutions.py"
KERNELS = "tests/generated/test_kernel_equations.py"
BAD_INPUT = "tests/simulate/test_bad_input.py"
SCENES = "tests/simulate/test_paper_scenes.py"
EQUATIONS = "tests/checks/test_equations.py"
BASELINE = ("rods", "check", "--quiet", "--baseline", "checks/baseline.json")
LANCRET_DERIVE = "tests/derive/test_lancret.py"
LANCRET_CHECKS = "tests/checks/test_lancret.py"
LANCRET_SCENES = "tests/simulate/test_lancret_scenes.py"
JACOBI_KERNELS = "tests/generated/test_jacobi_kernels.py"
ELASTICA = "tests/simulate/test_elastica.py"
STABILITY = "tests/simulate/test_stability.py"
ESTIMATES = "tests/hard/test_estimates.py"
NUMERICS = "tests/simulate/test_numerics.py"
BENCH_ROWS = "tests/bench/test_rows.py"

FAULTS = (
    # the derivation (regenerated)
    Fault("statics-cross-order", "M' = d3 x F instead of F x d3", "derive/statics.py",
          "- cross(force, TANGENT)", "- cross(TANGENT, force)", (SOLUTIONS,), True),
    Fault("statics-constitutive", "M3 = B k3 instead of C k3", "derive/statics.py",
          "C(s) * twist[2])", "B(s) * twist[2])", (SOLUTIONS,), True),
    Fault("frenet-hel_k3-sign", "k3 = -d1' . d2", "derive/frenet.py",
          "_director_derivative(directors, rotation, 0).dot(directors[:, 1])",
          "-_director_derivative(directors, rotation, 0).dot(directors[:, 1])", (SOLUTIONS, KERNELS), True),
    Fault("twist-rate-plus-torsion", "xi' = M3 / C + tau_F", "derive/frenet.py",
          "return Eq(rate, solve_linear(director_twist.rhs - twist_law.rhs, rate))",
          "return Eq(rate, solve_linear(director_twist.rhs - twist_law.rhs, rate) + 2 * tau(s))", (KERNELS, SCENES), True),
    Fault("kernel-curvature-d1-factor", "k_F' of the helix doubled", "derive/kernels.py",
          'helix_curvature.diff(s), "B must', '2 * helix_curvature.diff(s), "B must', (KERNELS,), True),
    Fault("kernel-force-normal-sign", "F . n = +(B k_F)'", "derive/kernels.py",
          '"F . n = -(B k_F)\'.", force[0])', '"F . n = -(B k_F)\'.", -force[0])', (KERNELS,), True),
    Fault("kernel-turning-rate", "theta' = k_F sin(alpha)", "derive/kernels.py",
          "expand(helix_curvature / sin(axis_angle))", "expand(helix_curvature * sin(axis_angle))", (KERNELS, SCENES), True),
    Fault("kernel-initial-radius", "x(0) divided by one leg instead of the hypotenuse", "derive/kernels.py",
          "return UnevaluatedExpr(numerator / h) / h", "return UnevaluatedExpr(numerator / h) / legs[0]", (KERNELS,), True),
    Fault("kernel-ring-d2-order", "ring B'' printed as B'", "derive/kernels.py",
          'result("ring").rhs.diff(s, 2))', 'result("ring").rhs.diff(s, 1))', (KERNELS,), True),
    Fault("planar-f3-sign", "f3 = -(B k_F)'' / k_F", "derive/planar.py",
          "return Eq(f3(s), solve_linear(planar_2, f3(s)))", "return Eq(f3(s), -solve_linear(planar_2, f3(s)))",
          (KERNELS, SOLUTIONS), True),
    Fault("helical-f3-factor", "(f3_2) doubled", "derive/helical.py",
          "return Eq(f3(s), restore(expand(solve_linear(expand(value.doit()), f3(s)))))",
          "return Eq(f3(s), 2 * restore(expand(solve_linear(expand(value.doit()), f3(s)))))", (KERNELS, SOLUTIONS), True),
    Fault("printed-dif3r-corrected", "the misprint of (dif3r) transcribed as correct", "derive/printed.py",
          '_eq("dif3r", d(_B * _kF) + d(_f3)),', '_eq("dif3r", _kF * d(_B * _kF) + d(_f3)),', (EQUATIONS, BASELINE), True),
    Fault("lancret-force-sign", "f3 on the branch with the sign of w'' flipped", "derive/lancret.py",
          "frenet = force.subs(values).subs(f3(s), tension.rhs)", "frenet = force.subs(values).subs(f3(s), -tension.rhs)",
          (LANCRET_SCENES, LANCRET_DERIVE), True),
    Fault("lancret-closed-form-centre", "the closed form centred at -s0", "derive/lancret.py",
          "subs(slope, -curvature_of_q * s0)", "subs(slope, curvature_of_q * s0)", (LANCRET_DERIVE,), True),
    Fault("lancret-kernel-torsion-d1", "tau_F' of the branch doubled", "derive/kernels.py",
          'f"Derivative {n} of tau_F = 1 / (lambda w^2).",\n                     torsion.diff(s, n)',
          'f"Derivative {n} of tau_F = 1 / (lambda w^2).",\n                     2 * torsion.diff(s, n)', (KERNELS,), True),
    # the judges
    Fault("t6-ode-step-vacuous", "T6 accepts any factor between (eq_B2) and the w equation", "checks/theorems.py",
          "not ratio.has(Derivative) and ratio != 0 and not denominator.has(Derivative)", "ratio != 0", (LANCRET_CHECKS,)),
    Fault("lancret-admissible-sign", "the outer branch taken for the inner one", "simulate/families.py",
          'sign = 1.0 if settings["branch"] == "inner" else -1.0', 'sign = -1.0 if settings["branch"] == "inner" else 1.0',
          (LANCRET_SCENES,)),
    Fault("t1-self-compare", "T1 compares the reduced (dif_3) with itself", "checks/theorems.py",
          "_identity(reduced - condition)", "_identity(reduced - reduced)", (JUDGES,)),
    Fault("t2-vacuous", "T2's dsolve step always passes", "checks/theorems.py",
          "not solution.rhs.has(s)),", "True),", (JUDGES,)),
    Fault("t3-counterexample-hardwired", "T3's counterexample step wired to fail", "checks/theorems.py",
          "failing = all_zero(component_residuals(on_inhomogeneous)).zero is False", "failing = True", (JUDGES,)),
    Fault("t3-necessity-vacuous", "T3's necessity step always passes", "checks/theorems.py",
          "solve_linear(residual, Derivative(B(s), s)) == 0),", "True),", (JUDGES,)),
    Fault("t4-constant", "T4 replaced by the constant True", "checks/theorems.py",
          'all(x == 0 for x in result("F2_on_helix"))', "True", (JUDGES,)),
    Fault("t5-root-count-vacuous", "T5 no longer needs a tau_F' factor", "checks/theorems.py",
          "len(derivative_factor) == 1 and all(", "len(derivative_factor) >= 0 and all(", (JUDGES,)),
    Fault("t5-factor-self-compare", "T5 compares the factored form with itself", "checks/theorems.py",
          "_identity(reduced - Derivative(tau(s), s) * (M3 - 3 * constant_stiffness * tau(s)))",
          "_identity(reduced - reduced)", (JUDGES,)),
    Fault("solutions-only-abc", "the (a)-(f) row checks (a)-(c) only", "checks/solutions.py",
          'for label in "abcdef":', 'for label in "abc":', (JUDGES,)),
    Fault("solutions-no-directors", "the vector form drops d_i' = k x d_i", "checks/solutions.py",
          "residuals += list(derivative(d) - k_lab.cross(d))", "residuals += []", (JUDGES,)),
    Fault("integrated-tolerance-loose", "the 30-digit check accepts 1e-15", "checks/solutions.py",
          "threshold = 5 - digits", "threshold = 15 - digits", (JUDGES, BASELINE)),
    Fault("undecided-counts-as-verified", "an undecided solution row reads verified", "checks/solutions.py",
          "{True: VERIFIED, False: FAILED, None: UNDECIDED}[test.zero]",
          "{True: VERIFIED, False: FAILED, None: VERIFIED}[test.zero]", (JUDGES,)),
    Fault("zero-any-point", "the numeric layer says zero when one point is small", "checks/zero.py",
          "if all(v <= mpmath.mpf(10) ** (10 - digits)", "if any(v <= mpmath.mpf(10) ** (10 - digits)", (JUDGES,)),
    Fault("helix-frame-normal", "the judge's helix normal flipped", "checks/frames.py",
          "normal = tangent.diff(theta(s)) / sin(angle)", "normal = -tangent.diff(theta(s)) / sin(angle)", (SOLUTIONS,)),
    Fault("audit-misprint-is-match", "a nonzero difference is called a match", "checks/equations.py",
          "if verdict.zero is True:", "if verdict.zero is not None:", (EQUATIONS,)),
    # the numerics and the user path
    Fault("estimate-at-samples-only", "the measured error looks at the samples only, not inside the panels",
          "simulate/solvers/centerline.py", "    return max(on_samples, between) + rounding\n",
          "    return on_samples + rounding\n", (ESTIMATES,)),
    Fault("estimate-no-truncation", "the measured error leaves out the mesh's truncation", "simulate/solvers/centerline.py",
          "numpy.abs(ours - fine).max() + numpy.abs(same - fine).max()", "numpy.abs(ours - same).max()", (ESTIMATES,)),
    Fault("estimate-no-floor", "the conditioning floor is left out of the error", "simulate/solvers/centerline.py",
          "    error += floor\n", "    error += 0 * floor\n", (ESTIMATES,)),
    Fault("estimate-no-axial-rounding", "the rounding of z = cos(alpha) s is left out of the error",
          "simulate/solvers/centerline.py", "    return (1.0 if abs(ca) == 1 else 1.5) * EPS",
          "    return 0 * (1.0 if abs(ca) == 1 else 1.5) * EPS", (ESTIMATES + "::test_a_nearly_straight_helix_counts_the_rounding_of_its_axial_coordinate",)),
    Fault("graded-panels-merged", "the panels graded at a dip are replaced by equal panels",
          "simulate/solvers/centerline.py", "if not len(breaks) and LONG_EPS <= EPS / 100:", "if LONG_EPS <= EPS / 100:",
          (NUMERICS + "::test_the_panels_graded_at_a_dip_are_kept_in_the_centerline_mesh",)),
    Fault("tails-in-quadrature", "the panel tails above the noise are summed in quadrature, as if independent",
          "simulate/solvers/spectral.py", "truncation = (float(tails[~noisy].sum())",
          "truncation = (float(numpy.sqrt(numpy.sum(tails[~noisy] ** 2)))",
          (NUMERICS + "::test_panel_tails_add_up_linearly_and_the_noisy_ones_in_quadrature",)),
    Fault("tolerance-share", "each panel's share of the tolerance grows as the square root of its width",
          "simulate/solvers/spectral.py", "share = tolerance * (hi - lo) / length",
          "share = tolerance * numpy.sqrt((hi - lo) / length)",
          (NUMERICS + "::test_the_tolerance_is_shared_over_the_panels_in_proportion_to_their_width",)),
    Fault("shared-map-end", "the shared sample map leaves the last panel out of the last sample",
          "simulate/solvers/spectral.py", "    out[:, -1] = offsets[:, -1] + scaled[:, -1, :] @ grid.total\n",
          "    out[:, -1] = offsets[:, -1]\n",
          (NUMERICS + "::test_equal_panels_that_divide_uniform_samples_share_one_map_whatever_their_number",)),
    Fault("bumps-ignored", "only the minima of B are looked at: a narrow stiff bump is missed",
          "simulate/scene/features.py", "    maxima = (inner > values[:-2]) & (inner >= values[2:])\n",
          "    maxima = (inner > values[:-2]) & (inner >= values[2:]) & False\n",
          (NUMERICS + "::test_a_narrow_stiff_bump_is_found_with_its_width",)),
    Fault("dense-left-end", "a few-panel mesh's dense map leaves the previous panel out of each left end",
          "simulate/solvers/spectral.py", "dense[rows, count + p + 1:] = whole", "dense[rows, count + p + 2:] = whole",
          ("tests/simulate/test_numerics.py", SCENES)),
    Fault("proof-upper-end", "positivity accepted from the upper end of an enclosure", "simulate/scene/intervals.py",
          "return mpf_lt(fzero, x._mpi_[0])", "return mpf_lt(fzero, x._mpi_[1])", (BAD_INPUT,)),
    Fault("kink-sign", "sign(u) taken as 1 across a kink", "simulate/scene/intervals.py",
          "return UNBOUNDED  # a jump", "return iv.mpf(1)  # a jump", (BAD_INPUT,)),
    Fault("equilibrium-threshold", "a residual of 1e-4 passes as an equilibrium", "simulate/compute.py",
          "if worst > 1e-12 * scale:", "if worst > 1e-3 * scale:", (SCENES,)),
    Fault("tolerance-warning", "an unmet tolerance warns only when the integral did not converge", "simulate/compute.py",
          "if not shape.converged or not error <= scene.tolerance:", "if not shape.converged:", (BAD_INPUT,)),
    Fault("profile-derivative", "B' computed with a wrong factor", "simulate/scene/expressions.py",
          "value = formula.derivative(self._tree(order - 1))",
          "value = formula.mul(formula.number(1.001), formula.derivative(self._tree(order - 1)))", (SCENES,)),
    Fault("tree-derivative-cos-sign", "cos' = sin on the tree", "simulate/scene/formula.py",
          'return mul(number(-1), apply("sin", inner))', 'return apply("sin", inner)', ("tests/simulate/test_formula.py",)),
    Fault("tree-derivative-powers-gathered", "powers of one base gathered by multiplying their exponents",
          "simulate/scene/formula.py", "exponents[base] += exponent", "exponents[base] *= exponent",
          ("tests/simulate/test_formula.py",)),
    Fault("folder-not-retired", "the old folder is not moved aside before the swap", "simulate/output/files.py",
          "if target.exists() or target.is_symlink():", "if False:", (BAD_INPUT,)),
    Fault("json-nan", "summary.json may hold NaN", "simulate/output/files.py",
          "allow_nan=False", "allow_nan=True", (BAD_INPUT,)),
    Fault("same-stem", "two scenes with one stem write one folder", "rods/cli.py",
          "if scene.name in stems:", "if False:", (BAD_INPUT,)),
    # the second variation
    Fault("jacobi-tangent-fixed", "the moment balance perturbed with d3 held fixed", "derive/jacobi.py",
          "cross(force + eps * FORCE_VARIATION, directors[:, 2])", "cross(force + eps * FORCE_VARIATION, TANGENT)",
          (JACOBI_KERNELS, STABILITY), True),
    Fault("jacobi-frame-turning", "the Frenet frame's turning against the directors left out", "derive/jacobi.py",
          "frenet = rotation * system.subs(state) * rotation.T + turning", "frenet = rotation * system.subs(state) * rotation.T",
          (JACOBI_KERNELS, STABILITY), True),
    Fault("stability-real-pairs-only", "only exactly real pencil roots are candidates (double roots missed)",
          "simulate/solvers/stability.py", "(numpy.abs(steps.imag) <= 0.3 * numpy.abs(steps))", "(steps.imag == 0)", (STABILITY,)),
    Fault("stability-no-rounding", "the critical length's estimate without its rounding term", "simulate/solvers/stability.py",
          "+ ROUNDING * steps ** 0.5 * first", "+ 0.0", (STABILITY,)),
    Fault("elastica-simpson-weights", "the position step with Simpson's weights on the two middle stages merged wrongly",
          "simulate/solvers/elastica.py", "x += h / 6 * (cos(theta) + 2 * cos(t2) + 2 * cos(t3) + cos(t4))",
          "x += h / 6 * (cos(theta) + 4 * cos(t3) + cos(t4))", (ELASTICA,)),
    Fault("elastica-richardson", "the forward estimate divided by 150 instead of 15", "simulate/solvers/elastica.py",
          "error = float(numpy.max(numpy.abs(fine[2:, ::2] - coarse[2:]))) / 15",
          "error = float(numpy.max(numpy.abs(fine[2:, ::2] - coarse[2:]))) / 150", (ELASTICA,)),
    Fault("design-normal-flipped", "the target's coordinate along the start's normal taken with the wrong sign",
          "simulate/families.py", "return canonical[1], x0 - canonical[0]", "return canonical[1], canonical[0] - x0", (ELASTICA,)),
    Fault("stability-straight-full", "the straight rod tested on the full, degenerate system", "simulate/solvers/stability.py",
          'if scene.family == "straight":', "if False:", (STABILITY,)),
    # the bench's rows
    Fault("bench-ratio-inverted", "a ratio taken as faster / slower", "bench/user_path.py",
          "statistics.median(a / b for a, b in zip(rounds[slower], rounds[faster]))",
          "statistics.median(b / a for a, b in zip(rounds[slower], rounds[faster]))", (BENCH_ROWS,)),
    Fault("bench-estimate-factor-inverted", "estimate factors taken as error / estimate", "bench/user_path.py",
          'r["ours_estimate"] / r["ours_error"] if', 'r["ours_error"] / r["ours_estimate"] if', (BENCH_ROWS,)),
    Fault("bench-fewest-off-by-one", "the bisection stops one short, reporting a count that may be one too many",
          "bench/user_path.py", "while high - low > 1:", "while high - low > 2:", (BENCH_ROWS,)),
    Fault("bench-fewest-uncapped", "the doubling passes the most allowed", "bench/user_path.py",
          "high = min(2 * high, most)", "high = 2 * high", (BENCH_ROWS,)),
    Fault("bench-goal-direction", "an at-least goal judged as at-most and the reverse", "bench/run.py",
          "(measured >= target if at_least else measured <= target)",
          "(measured <= target if at_least else measured >= target)", (BENCH_ROWS,)),
    Fault("bench-script-half-width", "the script's Gauss-Legendre points spread over twice each gap", "bench/user_path.py",
          "half = numpy.diff(samples)[:, None] / 2", "half = numpy.diff(samples)[:, None]", (BENCH_ROWS,)),
    Fault("bench-jacobi-ratio-inverted", "the stability row divides the new scene by the Jacobi system", "bench/stability.py",
          'ratio = round_ratio(rounds, "jacobi", "new")', 'ratio = round_ratio(rounds, "new", "jacobi")', (BENCH_ROWS,)),
    Fault("bench-ratio-pair-swapped", "the script's ratio reported as script / new scene", "bench/user_path.py",
          '("over_script", "new", "script")', '("over_script", "script", "new")', (BENCH_ROWS,)),
    Fault("bench-jacobi-moment-sign", "the hand-written Jacobi system with M x w of the wrong sign", "bench/stability.py",
          "compliance @ (dM + numpy.cross(moment, w.T).T)", "compliance @ (dM - numpy.cross(moment, w.T).T)", (BENCH_ROWS,)),
)
