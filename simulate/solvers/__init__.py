"""The numerical methods, one module each: spectral antiderivatives and the centerline, Magnus
integrators, the elastica and design, the conjugate-point test. Numbers from kernels, no files."""
