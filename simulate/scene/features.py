"""Where a stiffness profile dips: theta' ~ 1/B spikes there, possibly between any mesh's nodes.

The profile is sampled densely, each sampled local minimum is refined by Newton's method on B'
(with B''), and its width sqrt(2 B_min / B'') sets breakpoints graded geometrically around it, so
the adaptive quadrature starts with panels that see the spike.
"""
import numpy

MAX_SAMPLES = 2 ** 20
SAMPLES_PER_UNIT = 64
DEEP = 0.5  # a dip matters when B_min is below this fraction of the profile's median


def dips(profile, length):
    """(position, width) of each significant local minimum of the profile on (0, length)."""
    count = int(min(MAX_SAMPLES, max(4001, SAMPLES_PER_UNIT * length + 1)))
    s = numpy.linspace(0.0, length, count)
    values = profile(s)
    typical = float(numpy.median(values))
    spacing = s[1] - s[0]
    found = []
    for i in numpy.flatnonzero((values[1:-1] <= values[:-2]) & (values[1:-1] <= values[2:])) + 1:
        if values[i] > DEEP * typical:
            continue
        x = s[i]
        for _ in range(30):
            slope, bend = float(profile(x, 1)), float(profile(x, 2))
            if not bend > 0:
                break
            step = slope / bend
            x = min(max(x - step, s[i - 1]), s[i + 1])
            if abs(step) <= 1e-15 * max(1.0, abs(x)):
                break
        low, bend = float(profile(x)), float(profile(x, 2))
        width = numpy.sqrt(2 * low / bend) if bend > 0 and low > 0 else spacing
        found.append((x, float(width)))
    return found


def breakpoints(profile, length, coarsest=8.0):
    """Panel edges graded around every dip: x, x +- w, x +- 2w, ... up to the coarsest panel length."""
    points = []
    for x, width in dips(profile, length):
        points.append(x)
        h = width
        while h < coarsest:
            points += [x - h, x + h]
            h *= 2
    return sorted({p for p in points if 0.0 < p < length})
