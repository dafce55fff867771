"""Pictures of a scene: 3-D with the helix axis for helices, a curvature-coloured line for planar curves."""
import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


def _png(fig):
    """The figure as PNG bytes; the figure is closed."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    return buffer.getvalue()


def _equal_3d(axes, points):
    centre = points.mean(axis=0)
    radius = numpy.max(numpy.ptp(points, axis=0)) / 2 or 1.0
    for set_limits, c in zip((axes.set_xlim, axes.set_ylim, axes.set_zlim), centre):
        set_limits(c - radius, c + radius)
    axes.set_box_aspect((1, 1, 1))


def figure_png(scene, s, centerline, curvature, axis=None):
    """PNG bytes of the scene's centerline; `axis` = (a point on the helix axis, its direction) for helices."""
    planar = numpy.ptp(centerline[:, 2]) < 1e-9 * max(1.0, numpy.ptp(centerline[:, :2]))
    fig = plt.figure(figsize=(6, 6), dpi=100)
    if planar:
        axes = fig.add_subplot()
        segments = numpy.stack([centerline[:-1, :2], centerline[1:, :2]], axis=1)
        lines = LineCollection(segments, array=curvature[:-1], cmap="viridis", linewidth=2)
        axes.add_collection(lines)
        fig.colorbar(lines, ax=axes, label="curvature $k_F$")
        axes.set_xlabel("x")
        axes.set_ylabel("y")
        axes.set_aspect("equal")
        axes.autoscale()
    else:
        axes = fig.add_subplot(projection="3d")
        axes.plot(*centerline.T, linewidth=1.2, label="centerline")
        if axis is not None:
            point, direction = (numpy.asarray(v, dtype=float) for v in axis)
            direction = direction / numpy.linalg.norm(direction)
            along = (centerline - point) @ direction
            ends = point + numpy.outer([along.min(), along.max()], direction)
            axes.plot(*ends.T, "k--", linewidth=1, label="helix axis")
        axes.set_xlabel("x")
        axes.set_ylabel("y")
        axes.set_zlabel("z")
        _equal_3d(axes, centerline)
        axes.legend(loc="upper left")
    axes.set_title(f"{scene.name}: {scene.family}, L = {scene.length:g}")
    return _png(fig)


def stability_png(scene, found):
    """PNG bytes of the clamped test's singularity measure against s, conjugate points marked."""
    fig, axes = plt.subplots(figsize=(7, 3.5), dpi=100)
    axes.axhline(0.0, color="0.6", linewidth=0.8)
    axes.plot(found.nodes, found.measure, linewidth=1.2, label=r"$\det J / \sqrt{\det \Phi^T \Phi}$")
    for number, point in enumerate(found.conjugate_points):
        axes.axvline(point, color="C3", linestyle="--", linewidth=1, label="conjugate points" if number == 0 else None)
    axes.set_xlabel("s")
    axes.set_ylabel("singularity measure")
    axes.set_xlim(0, scene.length)
    critical = "none in (0, L]: clamped stable" if found.critical_length is None else f"critical length {found.critical_length:.10g}"
    axes.set_title(f"{scene.name}: {critical}")
    axes.legend(loc="upper right")
    fig.tight_layout()
    return _png(fig)


def _plotted(axes, table):
    """The numeric summary scalars that vary over the sweep, most telling first (at most four; no error
    estimates or bounds)."""
    skip = {a.name for a in axes} | {"warnings", "samples", "tolerance", "length", "seconds"}
    names = []
    for name in sorted({k for row in table for k in row}):
        values = {row.get(name) for row in table if isinstance(row.get(name), (int, float)) and not isinstance(row.get(name), bool)}
        if name in skip or name.endswith(("_error", "_bound")) or name.startswith("constants.") or len(values) < 2:
            continue
        names.append(name)
    names.sort(key=lambda n: (PLOTTED_FIRST.index(n) if n in PLOTTED_FIRST else len(PLOTTED_FIRST), n))
    return names[:4]


PLOTTED_FIRST = ("critical_length", "critical_torsional_moment", "lowest_eigenvalues[0]", "constrained_index")


def sweep_png(name, axes, table):
    """PNG bytes of a sweep: a line per scalar over one varied name, a heat map per scalar over two."""
    shown = _plotted(axes, table)
    value = lambda row, key: row.get(key) if isinstance(row.get(key), (int, float)) and not isinstance(row.get(key), bool) else numpy.nan
    fig, panels = plt.subplots(1, max(len(shown), 1), figsize=(4.5 * max(len(shown), 1), 4), dpi=100, squeeze=False)
    for panel, key in zip(panels[0], shown):
        if len(axes) == 1:
            panel.plot(axes[0].values, [value(r, key) for r in table], "o-", markersize=3)
            panel.set_xlabel(axes[0].name)
            panel.set_ylabel(key)
        else:
            first, second = axes[0].values, axes[1].values
            grid = numpy.array([value(r, key) for r in table], dtype=float).reshape(len(first), len(second))
            image = panel.pcolormesh(numpy.array(second), numpy.array(first), numpy.ma.masked_invalid(grid), shading="nearest")
            fig.colorbar(image, ax=panel, label=key)
            panel.set_xlabel(axes[1].name)
            panel.set_ylabel(axes[0].name)
        panel.set_title(key)
    if not shown:
        panels[0][0].text(0.5, 0.5, "no scalar varies", ha="center", va="center")
    fig.suptitle(f"{name}: {len(table)} points")
    fig.tight_layout()
    return _png(fig)


def design_png(scene, s, centerline, curvature, bending):
    """PNG bytes of an inverse design: the target curvature and the designed B side by side, and the curve."""
    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(13, 4), dpi=100)
    left.plot(s, curvature, color="C0")
    left.set_xlabel("s")
    left.set_ylabel("target curvature $k_F$")
    middle.plot(s, bending, color="C3")
    middle.set_xlabel("s")
    middle.set_ylabel("designed stiffness $B$")
    segments = numpy.stack([centerline[:-1, :2], centerline[1:, :2]], axis=1)
    lines = LineCollection(segments, array=bending[:-1], cmap="viridis", linewidth=2)
    right.add_collection(lines)
    fig.colorbar(lines, ax=right, label="B")
    right.set_aspect("equal")
    right.autoscale()
    right.set_xlabel("x")
    right.set_ylabel("y")
    fig.suptitle(f"{scene.name}: the stiffness that makes the target curve an equilibrium")
    fig.tight_layout()
    return _png(fig)


def closed_ring_png(scene, moments, curves, michell, critical, shown, points, displacement):
    """PNG bytes of a twisted ring's stability: (a) the lowest eigenvalues of the constrained second
    variation against M3, Michell's sqrt(3) <B> K and the computed critical M3 marked; (b) the ring
    and the ring displaced along the lowest mode at M3 = `shown`."""
    energy, length = (f" {scene.units[1]}", f" ({scene.units[0]})") if scene.units else ("", "")
    fig = plt.figure(figsize=(12, 5), dpi=100)
    left = fig.add_subplot(1, 2, 1)
    left.axhline(0.0, color="0.6", linewidth=0.8)
    left.plot(moments, curves, color="C0", linewidth=1.2)
    left.axvline(michell, color="C2", linestyle=":", linewidth=1.5, label=rf"Michell $\sqrt{{3}}\,\langle B\rangle K$ = {michell:.6g}{energy}")
    if critical is not None:
        left.axvline(critical, color="C3", linestyle="--", linewidth=1, label=f"computed critical $M_3$ = {critical:.10g}{energy}")
    left.axvline(shown, color="0.4", linestyle="-.", linewidth=0.8, label=f"mode drawn at $M_3$ = {shown:.6g}{energy}")
    left.set_xlabel(f"torsional moment $M_3${energy and f' ({energy.strip()})'}")
    left.set_ylabel(r"lowest eigenvalues $\lambda / ((2\pi/L)^2 \langle B\rangle)$")
    left.set_xlim(moments[0], moments[-1])
    left.legend(loc="lower left", fontsize=8)
    right = fig.add_subplot(1, 2, 2, projection="3d")
    size = float(numpy.max(numpy.ptp(points, axis=0))) / 2 or 1.0
    moved = points + 0.2 * size * displacement
    closed = lambda a: numpy.vstack([a, a[:1]])
    right.plot(*closed(points).T, color="0.5", linewidth=1.2, label="ring")
    right.plot(*closed(moved).T, color="C3", linewidth=1.6, label="ring + lowest mode")
    _equal_3d(right, numpy.vstack([points, moved]))
    right.view_init(elev=35, azim=-50)
    right.set_xlabel(f"x{length}")
    right.set_ylabel(f"y{length}")
    right.set_zlabel(f"z{length}")
    right.legend(loc="upper left", fontsize=8)
    verdict = "none below the bound" if critical is None else f"{critical:.10g}{energy}"
    fig.suptitle(f"{scene.name}: critical torsional moment {verdict}")
    fig.tight_layout()
    return _png(fig)
