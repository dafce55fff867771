"""Work-precision benchmarks and the costs of the symbolic phases: `rods bench`."""
