"""Numbers from the generated kernels, in stages: scene/ (text -> Scene), solvers/ (fields -> numbers),
output/ (Result -> files); plan, families, compute, run, sweep and cluster orchestrate them at this level."""
