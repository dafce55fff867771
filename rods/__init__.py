"""Command line of the inhomogeneous-rod toolkit: argument parsing and dispatch only."""
