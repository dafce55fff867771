"""Unit vectors of a scene's directions (initial_frame) without overflow or underflow in the norm."""
import math


def unit(vector):
    """vector / |vector|, the norm taken after scaling by the largest component (so 1e308 or 1e-320 components
    neither overflow nor underflow); None when the vector is zero or has a component that is not finite."""
    values = [float(x) for x in vector]
    if not all(math.isfinite(x) for x in values):
        return None
    largest = max(abs(x) for x in values)
    if largest == 0:
        return None
    scaled = [x / largest for x in values]
    size = math.sqrt(sum(x * x for x in scaled))
    return tuple(x / size for x in scaled)
