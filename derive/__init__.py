"""Symbolic derivation of the equilibria of inhomogeneous Kirchhoff rods (SymPy only)."""
