"""Where a stiffness profile has a feature the mesh must see: theta' ~ 1/B spikes where B dips and
drops where B bumps, possibly between any mesh's nodes.

The profile is sampled densely; each sampled local extremum is refined by Newton's method on B'
(with B''), and its width sqrt(2 |B_x - B_typical| / |B''|) sets breakpoints graded geometrically
around it, so that the adaptive quadrature starts with panels that see it. A feature is a deep dip
(B_min below DEEP times the median) or an isolated narrow extremum of either kind: narrower than
NARROW and than a tenth of the distance to the next extremum (an oscillation is not a feature; the
adaptive mesh resolves it as it is). Lengths (the sampling density, NARROW, the coarsest panel) are in
the scene's length unit `unit` (families.length_unit), so that the scan is the same in any units.
"""
import numpy

MAX_SAMPLES = 2 ** 20
SAMPLES_PER_UNIT = 64  # per length unit
DEEP = 0.5  # a dip matters when B_min is below this fraction of the profile's median
NARROW = 4.0  # an isolated extremum narrower than this (half the coarsest graded panel; length units) is a feature
ISOLATED = 0.1  # ... when also narrower than this fraction of the distance to the next extremum
NOTICEABLE = 1e-6  # ... and when it moves B by more than this fraction of the median
TYPICAL_SAMPLES = 1 << 16  # the median is taken over at most about this many of the samples


def _refined(profile, x, lo, hi, unit=1.0):
    """The critical point of the profile near x in [lo, hi], by Newton's method on B' (with B'')."""
    for _ in range(30):
        slope, bend = float(profile(x, 1)), float(profile(x, 2))
        if not abs(bend) > 0:
            break
        step = slope / bend
        x = min(max(x - step, lo), hi)
        if abs(step) <= 1e-15 * max(unit, abs(x)):
            break
    return x


def _found(profile, length, unit=1.0):
    """(position, width, deep) of each deep dip and each isolated narrow extremum on (0, length)."""
    count = int(min(MAX_SAMPLES, max(4001, SAMPLES_PER_UNIT * (length / unit) + 1)))
    s = numpy.linspace(0.0, length, count)
    values = profile(s)
    # the median of at most TYPICAL_SAMPLES of them, evenly strided: a scale, robust to a narrow feature, at a
    # fraction of the cost of partitioning all of them (on a long rod)
    typical = float(numpy.median(values[::max(1, values.size // TYPICAL_SAMPLES)]))
    spacing = s[1] - s[0]
    inner = values[1:-1]
    # strictly below (above) the left neighbour: a flat stretch counts once, at its left end
    minima = (inner < values[:-2]) & (inner <= values[2:])
    maxima = (inner > values[:-2]) & (inner >= values[2:])
    extrema = numpy.flatnonzero(minima | maxima) + 1
    # the sampled second difference screens the extrema, so that B' and B'' are formed only for candidates
    bends = numpy.abs(values[extrema - 1] - 2 * values[extrema] + values[extrema + 1]) / spacing ** 2
    noticeable = extrema[numpy.abs(values[extrema] - typical) > NOTICEABLE * abs(typical)]  # not rounding's wiggles
    is_deep = minima[extrema - 1] & (values[extrema] <= DEEP * typical)
    depth = numpy.abs(values[extrema] - typical)
    distance = _to_nearest(extrema, noticeable, s, length)
    with numpy.errstate(divide="ignore", invalid="ignore"):
        sampled = numpy.where(bends > 0, numpy.sqrt(2 * depth / bends), spacing)
    narrow = (depth > NOTICEABLE * abs(typical)) & (sampled < 2 * NARROW * unit) & (sampled < 2 * ISOLATED * distance)
    found = []
    candidate = is_deep | narrow  # the rest are neither deep nor narrow even as sampled
    for i, deep, distance in zip(extrema[candidate], is_deep[candidate], distance[candidate]):
        x = _refined(profile, s[i], s[i - 1], s[i + 1], unit)
        value, bend = float(profile(x)), float(profile(x, 2))
        depth = abs(value - typical)
        width = numpy.sqrt(2 * (value if deep else depth) / abs(bend)) if abs(bend) > 0 and value > 0 else spacing
        if not deep and not (width < NARROW * unit and width < ISOLATED * distance):
            continue
        found.append((x, float(width), bool(deep)))
    return found


def _to_nearest(extrema, noticeable, s, length):
    """For each extremum (an index into s), the distance to the nearest noticeable extremum other than
    itself, or `length` where there is none."""
    place = numpy.searchsorted(noticeable, extrema)
    distance = numpy.full(extrema.size, float(length))
    left = place >= 1
    distance[left] = numpy.abs(s[noticeable[place[left] - 1]] - s[extrema[left]])
    # the next one to the right: at place, unless that is the extremum itself
    at = numpy.minimum(place, max(noticeable.size - 1, 0))
    itself = (place < noticeable.size) & (noticeable[at] == extrema) if noticeable.size else numpy.zeros(extrema.size, bool)
    right = place + itself
    has = right < noticeable.size
    distance[has] = numpy.minimum(distance[has], numpy.abs(s[noticeable[right[has]]] - s[extrema[has]]))
    return distance


def features(profile, length, unit=1.0):
    """(position, width) of each deep dip and each isolated narrow extremum of the profile on (0, length)."""
    return [(x, width) for x, width, _ in _found(profile, length, unit)]


def dips(profile, length, unit=1.0):
    """(position, width) of each deep local minimum of the profile on (0, length)."""
    return [(x, width) for x, width, deep in _found(profile, length, unit) if deep]


def breakpoints(profile, length, coarsest=8.0, unit=1.0):
    """Panel edges graded around every feature: x, x +- w, x +- 2w, ... up to the coarsest panel length
    (in length units)."""
    points = []
    for x, width in features(profile, length, unit):
        points.append(x)
        h = width
        while h < coarsest * unit:
            points += [x - h, x + h]
            h *= 2
    return sorted({p for p in points if 0.0 < p < length})
