"""work_precision.png: error against wall time, log-log, one panel per scene, one line per method."""
import io
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FLOOR = 1e-17  # errors below are drawn on this line (the 50-digit methods reach far below)


def work_precision_png(records):
    scenes = list(dict.fromkeys(r.scene for r in records))
    columns = min(2, len(scenes))
    rows = math.ceil(len(scenes) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(6.5 * columns, 4.8 * rows), dpi=100, squeeze=False)
    for axis, scene in zip(axes.flat, scenes):
        for method in dict.fromkeys(r.method for r in records if r.scene == scene):
            mine = sorted((r for r in records if r.scene == scene and r.method == method), key=lambda r: r.seconds)
            axis.loglog([r.seconds for r in mine], [max(r.error, FLOOR) for r in mine], marker="o", markersize=3,
                        linewidth=1, label=method)
        axis.set_title(scene)
        axis.set_xlabel("wall time per run (s, median)")
        axis.set_ylabel(f"end-point error |x(L) - x_ref(L)| (floor {FLOOR:g})")
        axis.grid(True, which="major", alpha=0.3)
        axis.legend(fontsize=7)
    for axis in list(axes.flat)[len(scenes):]:
        axis.set_visible(False)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


def user_path_png(in_length, in_tolerance):
    """user_path.png: seconds per call against L (left) and against the tolerance at L = 130 (right),
    for a new scene, the repeated call, the closed-form script, the best fixed mesh and DOP853 (hollow: tolerance missed)."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), dpi=100)
    for axis, rows, key, label in ((axes[0], in_length, "length", "rod length L"),
                                   (axes[1], in_tolerance, "tolerance", "tolerance (L = 130)")):
        x = [r[key] for r in rows]
        axis.loglog(x, [r["new_seconds"] for r in rows], marker="o", label="rods.compute, a new scene")
        axis.loglog(x, [r["repeated_seconds"] for r in rows], marker="o", linestyle=":", label="rods.compute, repeated call")
        script = [(v, r["script_seconds"]) for v, r in zip(x, rows) if r["script_seconds"]]
        if script:
            axis.loglog(*zip(*script), marker="D", label="closed-form Gauss-Legendre script")
        fixed = [(v, r["fixed_seconds"]) for v, r in zip(x, rows) if r["fixed_seconds"]]
        if fixed:
            axis.loglog(*zip(*fixed), marker="s", label="best fixed mesh (same samples)")
        axis.loglog(x, [r["dop853_seconds"] for r in rows], marker="^", label="DOP853, scalar right-hand side")
        missed = [(v, r["dop853_seconds"]) for v, r in zip(x, rows) if not r["dop853_met"]]
        if missed:
            axis.loglog(*zip(*missed), marker="^", linestyle="none", markersize=11, markerfacecolor="white",
                        color="black", label="DOP853 misses the tolerance")
        if key == "tolerance":
            axis.invert_xaxis()
        axis.set_xlabel(label)
        axis.set_ylabel("seconds per call (loop median)")
        axis.grid(True, which="major", alpha=0.3)
        axis.legend(fontsize=7)
    axes[0].set_title("fig2c, tolerance 1e-10 (1301 samples at L = 130, one every 0.1 beyond)")
    axes[1].set_title("fig2c, L = 130, 1301 samples")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()
