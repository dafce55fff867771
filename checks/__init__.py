"""Judges of the derivation and of the generated code: they compare and verify, never derive."""
