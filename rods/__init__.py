"""The inhomogeneous-rod toolkit: the command line (rods.cli) and a small Python API.

    scene = rods.load("scenes/fig2c.toml")        # or rods.loads(toml_text, "name.toml")
    result = rods.compute(scene, want=["centerline", "curvature"])
    result.s, result["centerline"], result.summary

Nothing here touches the disk but `load`. Bad input raises rods.SceneError, whose message names
the file, the table and the key. The imports are deferred, so `rods --help` stays quick.
"""

import functools

__all__ = ["SceneError", "compute", "load", "loads"]


def load(path):
    """Read and validate a scene file (TOML) into a Scene."""
    from simulate.scene.schema import load as load_scene

    return load_scene(path)


def loads(text, name="scene.toml"):
    """Validate scene text; `name` stands for the file in messages."""
    from simulate.scene.schema import loads as loads_scene

    return loads_scene(text, name)


def compute(scene, want=None):
    """Compute what the scene asks for (or `want`, a list of quantities) in memory: a Result with
    `.s`, `result[name]` (an (n,) or (n, k) array, `result["figure"]` PNG bytes) and `.summary`."""
    return _compute_scene()(scene, want)


@functools.cache
def _compute_scene():
    """simulate.compute.compute, imported on the first call (an import statement costs on every one)."""
    from simulate.compute import compute as compute_scene

    return compute_scene


def __getattr__(name):
    if name == "SceneError":
        from simulate.scene.errors import SceneError

        return SceneError
    raise AttributeError(f"module 'rods' has no attribute {name!r}")
