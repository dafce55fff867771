"""What a scene asks for and what that needs: a small dependency graph of quantities."""

# quantity: (quantities it needs, stiffness inputs it evaluates)
GRAPH = {
    "equilibrium": ((), ("B'",)),
    "curvature": ((), ("B",)),
    "torsion": ((), ("B",)),
    "turning-angle": ((), ("B",)),
    "frenet-frame": (("turning-angle",), ()),
    "centerline": (("turning-angle",), ()),
    "twist-density": ((), ("C",)),
    "twist-angle": (("twist-density", "torsion"), ("C",)),
    "material-frame": (("frenet-frame", "twist-angle"), ("C",)),
    "force": (("curvature", "torsion"), ("B", "B'", "B''")),
    "moment": (("frenet-frame", "curvature"), ("B",)),
    "residual": (("curvature", "torsion", "force"), ("B", "B'", "B''", "B'''")),
    "stiffness": ((), ("B",)),
    "stability": ((), ("B", "B'", "B''", "C")),
    "figure": (("centerline", "curvature"), ()),
}


def needs_verdict(scene):
    """Families that can fail to be an equilibrium get their deciding residual first."""
    return scene.family == "circular-helix" or (scene.family == "planar" and scene.torsional_moment != 0)


def plan(scene):
    """Quantities to compute, dependencies first, each once; nothing is evaluated here."""
    ordered = []

    def visit(quantity):
        if quantity in ordered:
            return
        for dependency in GRAPH[quantity][0]:
            visit(dependency)
        ordered.append(quantity)

    if needs_verdict(scene):
        visit("equilibrium")
    for quantity in scene.want:
        visit(quantity)
    return ordered


def inputs(scene, quantities):
    """Stiffness inputs the plan evaluates (B and its derivatives, C)."""
    needed = []
    for quantity in quantities:
        for item in GRAPH[quantity][1]:
            if item not in needed:
                needed.append(item)
    if scene.family in ("ring", "lancret", "design"):
        own = f"B ({scene.family})"
        needed = [item.replace("B", own) for item in needed if item.startswith("B")] + [i for i in needed if i == "C"]
    return needed


def describe(scene):
    """The plan as text, for `rods scene --plan`."""
    quantities = plan(scene)
    length = f" {scene.units[0]}" if scene.units else ""
    lines = [f"scene {scene.name}: family {scene.family}, L = {scene.length:g}{length}, {scene.samples} samples, "
             f"tolerance {scene.tolerance:g}{length}"]
    if scene.units:
        lines.append(f"  units: lengths in {scene.units[0]}, energies in {scene.units[1]} (B and C in "
                     f"{scene.units[1]} {scene.units[0]}, M3 in {scene.units[1]})")
    for number, quantity in enumerate(quantities, 1):
        needs = ", ".join(GRAPH[quantity][0]) or "-"
        lines.append(f"  {number}. {quantity:15s} needs {needs}")
    lines.append(f"  evaluates: {', '.join(inputs(scene, quantities)) or 'nothing'}")
    lines.append(f"  writes: {', '.join(q for q in quantities if q in scene.want)} and summary.json")
    return "\n".join(lines)
