"""Numbers from the generated kernels, in stages: scene/ (text -> Scene), solvers/ (fields -> numbers),
output/ (Result -> files); plan, families, compute, run and sweep orchestrate them at this level."""
