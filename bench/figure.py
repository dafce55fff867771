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
