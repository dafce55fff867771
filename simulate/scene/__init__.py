"""Reading a scene: the TOML schema and its errors, the whitelisting expression tree, the profiles,
the interval proofs that a profile is positive and finite, and where it dips. Text in, a Scene out."""
