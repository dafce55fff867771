"""Run a scene: compute what its plan lists, write the tables asked for and summary.json."""
import time
from pathlib import Path

import numpy

from generated import numpy_kernels as kernels

from .centerline import canonical_frame, curve, placement
from .families import fields as family_fields
from .features import breakpoints
from .output import write_atomic, write_csv, write_json
from .plan import plan
from .spectral import antiderivative

EQUILIBRIUM, NOT_EQUILIBRIUM = "equilibrium", "not-an-equilibrium"
EXIT_OK, EXIT_TOLERANCE, EXIT_NOT_EQUILIBRIUM = 0, 1, 2


def _vectors(*arrays):
    return [a for array in arrays for a in array]


def run(scene, out_dir, strict=False):
    """Compute and write one scene; returns (exit status, summary dict)."""
    started = time.perf_counter()
    if scene.family != "ring":
        scene.bending.check_positive(scene.length)
    if scene.twisting is not None and {"twist-density", "material-frame"} & set(scene.want):
        scene.twisting.check_positive(scene.length)
    fields = family_fields(scene)
    s = numpy.linspace(0.0, scene.length, scene.samples)
    quantities = plan(scene)
    computed, tables, warnings, values = {}, {}, [], {}
    verdict = EQUILIBRIUM

    def record(name, method, seconds, error=None, evaluations=None):
        computed[name] = {"method": method, "error_estimate": error, "seconds": round(seconds, 6), "evaluations": evaluations}

    for quantity in quantities:
        tick = time.perf_counter()
        if quantity == "equilibrium":
            dense = numpy.linspace(0.0, scene.length, max(scene.samples, 4001))
            residual = numpy.abs(fields.equilibrium_residual(dense))
            scale = max(1.0, float(numpy.max(numpy.abs(fields.bending(dense)))))
            worst = float(residual.max())
            if worst > 1e-12 * scale:
                verdict = NOT_EQUILIBRIUM
            values["equilibrium_residual_max"] = worst
            values["equilibrium_residual_at"] = float(dense[residual.argmax()])
            record(quantity, f"max over {dense.size} points of {fields.equilibrium_source}", time.perf_counter() - tick)
            if verdict == NOT_EQUILIBRIUM:
                break
        elif quantity == "curvature":
            values["curvature"] = fields.curvature(s)
            tables["curvature"] = (["s", "curvature"], [s, values["curvature"]])
            record(quantity, f"generated kernel ({scene.family})", time.perf_counter() - tick, 0.0, s.size)
        elif quantity == "torsion":
            values["torsion"] = fields.torsion(s)
            tables["torsion"] = (["s", "torsion"], [s, values["torsion"]])
            record(quantity, f"generated kernel ({scene.family})", time.perf_counter() - tick, 0.0, s.size)
        elif quantity == "turning-angle":
            shape = curve(scene, fields)
            values["curve"] = shape
            values["theta"] = shape.angle(s)
            record(quantity, shape.method, time.perf_counter() - tick, None, shape.evaluations)
        elif quantity == "frenet-frame":
            rotation, offset = placement(scene, fields)
            frame = [rotation @ v for v in canonical_frame(values["theta"], fields.axis_angle)]
            values["frame"], values["placement"] = frame, (rotation, offset)
            stacked = numpy.stack(frame)  # (vector, component, sample)
            gram = numpy.einsum("ack,bck->kab", stacked, stacked)
            orthonormality = float(numpy.max(numpy.abs(gram - numpy.eye(3))))
            tables["frenet-frame"] = (["s"] + [f"{v}_{c}" for v in "tnb" for c in "xyz"], [s] + _vectors(*frame))
            record(quantity, "closed form in the turning angle", time.perf_counter() - tick, orthonormality)
        elif quantity == "centerline":
            rotation, offset = values["placement"]
            shape = values["curve"]
            points = rotation @ shape.position(s) + offset[:, None]
            values["centerline"] = points
            tables["centerline"] = (["s", "x", "y", "z"], [s, *points])
            computed["centerline"] = {"method": shape.method, "error_estimate": shape.error,
                                      "seconds": round(time.perf_counter() - tick + computed["turning-angle"]["seconds"], 6),
                                      "evaluations": shape.evaluations}
            if not shape.converged or shape.error > scene.tolerance:
                reason = f": {shape.note}" if shape.note else ""
                warnings.append(f"centerline: tolerance {scene.tolerance:g} not met (error estimate {shape.error:.3g}){reason}")
        elif quantity == "twist-density":
            values["twist_density"] = kernels.twist_density(scene.twisting(s), scene.torsional_moment)
            values["twist_rate"] = kernels.twist_rate(scene.twisting(s), fields.torsion(s), scene.torsional_moment)
            tables["twist-density"] = (["s", "k3", "xi_rate"], [s, values["twist_density"], values["twist_rate"]])
            record(quantity, "generated kernels (k3), twist_rate", time.perf_counter() - tick, 0.0, s.size)
        elif quantity == "twist-angle":
            rate = lambda x: kernels.twist_rate(scene.twisting(x), fields.torsion(x), scene.torsional_moment)[None, :]
            spikes = breakpoints(scene.bending, scene.length) + breakpoints(scene.twisting, scene.length)
            xi = antiderivative(rate, scene.length, scene.tolerance, max_nodes=scene.max_nodes, breakpoints=spikes)
            values["xi"] = xi(s)[0]
            record(quantity, "spectral (adaptive piecewise Chebyshev)", time.perf_counter() - tick, xi.error, xi.evaluations)
            if not xi.converged:
                warnings.append(f"twist-angle: tolerance {scene.tolerance:g} not met (error estimate {xi.error:.3g}): {xi.note}")
        elif quantity == "material-frame":
            tangent, normal, binormal = values["frame"]
            c, si = numpy.cos(values["xi"]), numpy.sin(values["xi"])
            directors = [c * normal + si * binormal, -si * normal + c * binormal, tangent]  # (def_xi)
            tables["material-frame"] = (["s"] + [f"d{i}_{c_}" for i in (1, 2, 3) for c_ in "xyz"], [s] + _vectors(*directors))
            record(quantity, "(def_xi) from the Frenet frame and xi", time.perf_counter() - tick)
        elif quantity == "force":
            B = fields.bending
            kF, dkF, tau = fields.curvature(s), fields.curvature_d1(s), fields.torsion(s)
            force = [kernels.force_normal(B(s), B(s, 1), kF, dkF),
                     kernels.force_binormal(B(s), kF, tau, scene.torsional_moment), fields.tension(s)]
            values["force"] = force
            values["force_max"] = float(numpy.max(numpy.linalg.norm(numpy.stack(force), axis=0)))
            tables["force"] = (["s", "F_n", "F_b", "F_t"], [s, *force])
            record(quantity, "generated kernels (F2)", time.perf_counter() - tick, None, s.size)
        elif quantity == "moment":
            tangent, _, binormal = values["frame"]
            moment = fields.bending(s) * values["curvature"] * binormal + scene.torsional_moment * tangent
            tables["moment"] = (["s", "M_x", "M_y", "M_z"], [s, *moment])
            record(quantity, "M = B k_F b + M3 t", time.perf_counter() - tick)
        elif quantity == "residual":
            B, M3 = fields.bending, scene.torsional_moment
            kF, dkF, ddkF = fields.curvature(s), fields.curvature_d1(s), fields.curvature_d2(s)
            tau, dtau = fields.torsion(s), fields.torsion_d1(s)
            residuals = [kernels.residual_dif_1(B(s), B(s, 1), kF, dkF, tau, dtau, M3),
                         kernels.residual_dif_2(B(s), B(s, 1), B(s, 2), kF, dkF, ddkF, tau, fields.tension(s), M3),
                         kernels.residual_dif_3(B(s), B(s, 1), kF, dkF, fields.tension_d1(s))]
            values["residual_max"] = float(max(numpy.max(numpy.abs(r)) for r in residuals))
            tables["residual"] = (["s", "dif_1", "dif_2", "dif_3"], [s, *residuals])
            record(quantity, "generated kernels (dif_1)-(dif_3)", time.perf_counter() - tick, None, s.size)
        elif quantity == "figure":
            from .figures import figure_png

            values["figure"] = figure_png(scene, s, values["centerline"].T, values["curvature"])
            record(quantity, "matplotlib", time.perf_counter() - tick)

    target = Path(out_dir) / scene.name
    for name, (header, columns) in tables.items():
        if name in scene.want:
            write_csv(target / f"{name}.csv", header, columns)
    if "figure" in values:
        write_atomic(target / "figure.png", values["figure"])

    summary = {
        "scene": scene.name, "family": scene.family, "verdict": verdict, "expected": scene.expect,
        "length": scene.length, "samples": scene.samples, "tolerance": scene.tolerance,
        "constants": {k: float(v) for k, v in fields.constants.items()},
        "axis_angle": fields.axis_angle, "initial_radius": fields.initial_radius,
        "computed": computed, "warnings": warnings,
        "seconds": round(time.perf_counter() - started, 6),
    }
    if scene.settings.get("closed") and "centerline" in values:
        points = values["centerline"]
        summary["closure_gap"] = float(numpy.linalg.norm(points[:, -1] - points[:, 0]))
        summary["total_turning"] = float(values["theta"][-1] - values["theta"][0])
    for key in ("equilibrium_residual_max", "equilibrium_residual_at", "force_max", "residual_max"):
        if key in values:
            summary[key] = values[key]
    if verdict == NOT_EQUILIBRIUM:
        skipped = [q for q in quantities if q not in computed]
        summary["not_computed"] = skipped
        summary["note"] = (f"not an equilibrium: {fields.equilibrium_source} reaches {values['equilibrium_residual_max']:.6g} "
                           f"at s = {values['equilibrium_residual_at']:.6g}; nothing else was computed")
    write_json(target / "summary.json", summary)

    status = EXIT_OK
    if verdict != scene.expect:
        status = EXIT_NOT_EQUILIBRIUM
    elif strict and warnings:
        status = EXIT_TOLERANCE
    return status, summary
