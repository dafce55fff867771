"""The inhomogeneous-rod toolkit: the command line (rods.cli) and a small Python API.

    scene = rods.load("scenes/fig2c.toml")        # or rods.loads(toml_text, "name.toml")
    result = rods.compute(scene, want=["centerline", "curvature"])
    result.s, result["centerline"], result.summary

Nothing here touches the disk but `load` (and `compute` given a path). Bad input raises
rods.SceneError, whose message names the file, the table and the key, as the command line does:
`compute` validates every scene it is given, however it was made (`load`, `loads`,
`dataclasses.replace`). The imports are deferred, so `rods --help` stays quick.
"""

import functools
import os

from simulate.scene.errors import SceneError  # a small module: the error is there for `except rods.SceneError`

__all__ = ["SceneError", "compute", "load", "loads"]


def load(path, allowed_folders=()):
    """Read and validate a scene file (TOML) into a Scene; the files it names are read from its folder
    and below, or from `allowed_folders`."""
    from simulate.scene.schema import load as load_scene

    if isinstance(path, str) and _looks_like_text(path):
        first = path.strip().splitlines()[0][:40]
        raise SceneError("scene", f"{first!r}... looks like scene text, not a file's path: read text with rods.loads(text)")
    return load_scene(path, allowed_folders)


def _looks_like_text(path):
    """A string that is scene text rather than a path: several lines, or a TOML table header first."""
    return "\n" in path or (path.lstrip().startswith("[") and not os.path.exists(path))


def loads(text, name="scene.toml", allowed_folders=()):
    """Validate scene text; `name` stands for the file in messages (its folder for the files it names)."""
    from simulate.scene.schema import loads as loads_scene

    return loads_scene(text, name, allowed_folders)


def compute(scene, want=None):
    """Compute what the scene asks for (or `want`, a list of quantities) in memory: a Result with
    `.s`, `result[name]` (an (n,) or (n, k) array, `result["figure"]` PNG bytes, `result["stability"]`
    the clamped test) and `.summary`. `scene` is a Scene or the path of a scene file (str or Path)."""
    if isinstance(scene, (str, os.PathLike)):
        scene = load(scene)
    return _compute_scene()(scene, want)


@functools.cache
def _compute_scene():
    """simulate.compute.compute, imported on the first call (an import statement costs on every one)."""
    from simulate.compute import compute as compute_scene

    return compute_scene
