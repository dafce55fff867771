"""Writing a result: strict JSON and CSV, atomic folder swaps, and the matplotlib pictures.
Nothing here computes a quantity."""
