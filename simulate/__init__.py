"""Numbers from the generated kernels: scenes, plans, centerlines, frames, forces, figures."""
