"""Where a stiffness profile has a feature the mesh must see: theta' ~ 1/B spikes where B dips and
drops where B bumps, possibly between any mesh's nodes.

The profile is sampled (`_samples`): every COARSENING fine spacings over the whole rod, and at the
fine spacing (SAMPLES_PER_UNIT per length unit, at least MIN_SAMPLES over the rod) only around the
coarse samples where B is not smooth at the coarse spacing, that is where its sixth difference is
neither below SMOOTH times its fourth (differences that decay: B varies on a scale of several coarse
spacings there, and the coarse samples see its extrema as the fine ones would) nor below FLAT times
the profile's median (nothing there moves B by a noticeable amount between coarse samples). A feature
of width down to a fraction of the coarse spacing shows in the coarse samples' differences long
before it shows as an extremum, so the fine samples go where the features are.

Each sampled local extremum is refined by Newton's method on B' (with B''), and its width
sqrt(2 |B_x - B_typical| / |B''|) sets breakpoints graded geometrically around it, so that the
adaptive quadrature starts with panels that see it. A feature is a deep dip (B_min below DEEP times
the median) or an isolated narrow extremum of either kind: narrower than NARROW and than a tenth of
the distance to the next extremum (an oscillation is not a feature; the adaptive mesh resolves it as
it is).
Lengths (the fine spacing, NARROW, the coarsest panel) are in the scene's length unit `unit`
(families.length_unit), so that the scan is the same in any units.
"""
import numpy

from . import variation
from .errors import SceneError

MAX_SAMPLES = 2 ** 20
MIN_SAMPLES = 4001
SAMPLES_PER_UNIT = 64  # per length unit
COARSENING = 8  # the whole rod is sampled every COARSENING fine spacings, the rest only where B is not smooth
SMOOTH = 0.25  # smooth at the coarse spacing: |6th difference| at most this times |4th difference| ...
FLAT = 1e-9  # ... or at most this fraction of the median (rounding's differences are far below it)
DEEP = 0.5  # a dip matters when B_min is below this fraction of the profile's median
NARROW = 4.0  # an isolated extremum narrower than this (half the coarsest graded panel; length units) is a feature
ISOLATED = 0.1  # ... when also narrower than this fraction of the distance to the next extremum
NOTICEABLE = 1e-6  # ... and when it moves B by more than this fraction of the median
TYPICAL_SAMPLES = 1 << 16  # the median is taken over at most about this many of the samples
MAX_GRADINGS = 60  # doublings of a feature's width up to the coarsest panel, at most
MAX_BREAKPOINTS = 1 << 16  # panel edges from all features
CHUNK = 1 << 14  # samples per evaluation: temporaries that stay in the cache (and out of fresh pages)


def _fine_count(length, unit=1.0):
    """Fine samples over [0, length]: SAMPLES_PER_UNIT per length unit, at least MIN_SAMPLES, at most MAX_SAMPLES."""
    return int(min(MAX_SAMPLES, max(MIN_SAMPLES, SAMPLES_PER_UNIT * (length / unit) + 1)))


def _rough(values, typical):
    """For each coarse sample, whether B is not smooth at the coarse spacing around it (see the module's text);
    the three samples at each end, which have no centred sixth difference, as their nearest one."""
    inner = numpy.empty(values.size - 6, dtype=bool)  # samples 3 ... n - 4
    for start in range(0, inner.size, CHUNK):
        part = values[start:start + CHUNK + 6]
        fourth = numpy.diff(part, 4)
        sixth = numpy.abs(numpy.diff(fourth, 2))
        inner[start:start + CHUNK] = (sixth > SMOOTH * numpy.abs(fourth[1:-1])) & (sixth > FLAT * abs(typical))
    return numpy.concatenate([numpy.repeat(inner[:1], 3), inner, numpy.repeat(inner[-1:], 3)])


def _evaluated(profile, points):
    """The profile at the points, CHUNK of them at a time."""
    if points.size <= CHUNK:
        return profile(points)
    values = numpy.empty(points.size)
    for start in range(0, points.size, CHUNK):
        values[start:start + CHUNK] = profile(points[start:start + CHUNK])
    return values


def _fine_cells(rough):
    """The cells (cell c between coarse samples c and c + 1) that a rough sample's sixth difference spans:
    sample i spans the cells i - 3 ... i + 2, so cell c is fine when a sample in c - 2 ... c + 3 is rough."""
    padded = numpy.concatenate([numpy.zeros(2, dtype=bool), rough, numpy.zeros(3, dtype=bool)])
    cells = rough.size - 1
    fine = numpy.zeros(cells, dtype=bool)
    for shift in range(6):
        fine |= padded[shift:shift + cells]
    return numpy.flatnonzero(fine)


def _samples(profile, length, unit=1.0):
    """(s, B(s), typical): coarse samples everywhere, fine ones where B is not smooth; the median of the coarse ones."""
    cells = max(7, -(-(_fine_count(length, unit) - 1) // COARSENING))  # fine spacing at most the one asked for
    coarse = numpy.arange(cells + 1) * (length / cells)
    coarse[-1] = length
    values = _evaluated(profile, coarse)
    # the median of at most TYPICAL_SAMPLES of them, evenly strided: a scale, robust to a narrow feature, at a
    # fraction of the cost of partitioning all of them (on a long rod)
    typical = float(numpy.median(values[::max(1, values.size // TYPICAL_SAMPLES)]))
    fine = _fine_cells(_rough(values, typical))
    if fine.size == 0:
        return coarse, values, typical
    steps = numpy.arange(1, COARSENING) / COARSENING
    inside = (coarse[fine, None] + (coarse[fine + 1] - coarse[fine])[:, None] * steps).reshape(-1)
    s = numpy.empty(coarse.size + inside.size)
    merged = numpy.empty_like(s)
    # coarse sample c is followed by the fine samples of cell c, when it is fine: it moves by COARSENING - 1
    # places for each fine cell before it
    at = numpy.arange(coarse.size) + (COARSENING - 1) * numpy.searchsorted(fine, numpy.arange(coarse.size))
    s[at], merged[at] = coarse, values
    rest = numpy.ones(s.size, dtype=bool)
    rest[at] = False
    s[rest] = inside
    merged[rest] = _evaluated(profile, inside)
    return s, merged, typical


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
    s, values, typical = _samples(profile, length, unit)
    inner = values[1:-1]
    # strictly below (above) the left neighbour: a flat stretch counts once, at its left end
    minima = (inner < values[:-2]) & (inner <= values[2:])
    maxima = (inner > values[:-2]) & (inner >= values[2:])
    extrema = numpy.flatnonzero(minima | maxima) + 1
    # the sampled second derivative (three points, unequal spacings) screens the extrema, so that B' and B''
    # are formed only for candidates
    left, right = s[extrema] - s[extrema - 1], s[extrema + 1] - s[extrema]
    spacing = (left + right) / 2
    bends = numpy.abs(values[extrema - 1] * right - values[extrema] * (left + right) + values[extrema + 1] * left) / (
        left * right * spacing)
    noticeable = extrema[numpy.abs(values[extrema] - typical) > NOTICEABLE * abs(typical)]  # not rounding's wiggles
    is_deep = minima[extrema - 1] & (values[extrema] <= DEEP * typical)
    depth = numpy.abs(values[extrema] - typical)
    distance = _to_nearest(extrema, noticeable, s, length)
    with numpy.errstate(divide="ignore", invalid="ignore"):
        sampled = numpy.where(bends > 0, numpy.sqrt(2 * depth / bends), spacing)
    narrow = (depth > NOTICEABLE * abs(typical)) & (sampled < 2 * NARROW * unit) & (sampled < 2 * ISOLATED * distance)
    found = []
    candidate = is_deep | narrow  # the rest are neither deep nor narrow even as sampled
    for i, deep, distance, gap in zip(extrema[candidate], is_deep[candidate], distance[candidate], spacing[candidate]):
        x = _refined(profile, s[i], s[i - 1], s[i + 1], unit)
        value, bend = float(profile(x)), float(profile(x, 2))
        depth = abs(value - typical)
        if not deep and not depth > NOTICEABLE * abs(typical):
            continue  # Newton left the extremum for where B is its typical value (a flank sampled as an extremum)
        width = numpy.sqrt(2 * (value if deep else depth) / abs(bend)) if abs(bend) > 0 and value > 0 else gap
        if not (width > 0 and numpy.isfinite(width)):
            width = gap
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


def _fine_spacing(length, unit=1.0):
    """The scan's fine spacing over [0, length] (as _samples lays it: the coarse cells split COARSENING ways)."""
    cells = max(7, -(-(_fine_count(length, unit) - 1) // COARSENING))
    return length / (cells * COARSENING)


def _graded(x, width, coarsest):
    """x, x +- w, x +- 2w, ... up to `coarsest`, from w no smaller than 2^-MAX_GRADINGS of it (closer ones are rounding apart)."""
    points, h = [x], max(width, coarsest * 2.0 ** -MAX_GRADINGS)
    for _ in range(MAX_GRADINGS + 1):
        if not h < coarsest:
            break
        points += [x - h, x + h]
        h *= 2
    return points


def breakpoints(profile, length, coarsest=8.0, unit=1.0):
    """Panel edges graded around every feature the scan finds (x, x +- w, x +- 2w, ... up to the coarsest
    panel length, in length units), and the edges of the pieces where enclosures find B varying faster
    than the scan's fine spacing (simulate.scene.variation). At most MAX_BREAKPOINTS, else the scene error."""
    points = []
    for x, width in features(profile, length, unit):
        points += _graded(x, width, coarsest * unit)
        if len(points) > MAX_BREAKPOINTS:
            break
    fine = _fine_spacing(length, unit)
    points += list(variation.edges(profile, length, unit, fine, COARSENING * fine, coarsest))
    found = sorted({p for p in points if 0.0 < p < length})
    if len(found) > MAX_BREAKPOINTS:
        where, text, symbol = (getattr(profile, name, "B") for name in ("where", "text", "symbol"))
        raise SceneError(where, f"{text!r}: {symbol} has features that ask for more than "
                                        f"{MAX_BREAKPOINTS} panel edges on [0, {length:g}]")
    return found
