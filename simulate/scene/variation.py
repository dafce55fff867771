"""Where a profile varies on a scale finer than the feature scan's samples: found by enclosures, not samples.

[0, L] is cut in SPLIT pieces, and each piece that is not accepted again, all pieces of one level
enclosed at once (simulate.scene.piece_intervals), until on every piece B is nearly linear at the
scan's coarse spacing Delta (features.COARSENING fine spacings): the enclosure of B' on the piece,
times min(width, Delta), is at most SMOOTH times B there (or max |B''| Delta, by which B' varies over
any stretch Delta wide, times Delta: a gently curved B is accepted on long pieces; where B' has no
enclosure, at a kink, the enclosure of B, times min(1, Delta / width)). A bump or a dip of height a
and width w makes B' vary by about 1.7 a / w, so it cannot hide in an accepted piece unless
a < SMOOTH w / (1.7 Delta) (for w = Delta / 8 and below: a below 0.5 %, and below 3e-5 at
w = 1e-4 u); it is cut down to pieces of about 0.18 w / sqrt(a). A piece accepted narrower than the
fine spacing is B varying faster than the scan can sample: the accepted pieces around it (graded by
the cutting itself) become panel edges, so that the adaptive quadrature starts on panels that see it.

A lower bump passes that slope test (a <= B w / (27 Delta)) yet can move x far beyond the tolerance, so
a piece is accepted only where also what B can hide from sampling at the fine spacing is small: on
every stretch narrower than the fine spacing B is within hidden.deviation (|dB|, from the enclosures of
B^(k), k up to 12) of a polynomial, and h |dB| <= HIDDEN B max(h, u). The sum over the pieces of
h |dB| / (B (B - |dB|)) is kept (`hidden_effect`): with theta' = c / B it bounds how far theta can move
per unit of |c|, and the centerline adds |c| L times it to its estimate.

Bounded work: a stretch longer than STRETCH u of failing pieces no wider than PRUNE u is a fast
variation all along (an oscillation: every mesh's samples fall in it and see it), not refined
further; more than MAX_PIECES pieces (more on a long rod), or a piece that cannot be cut in float64, refuse the scene
(SceneError naming the profile and the width it could not resolve) where the slope test still fails;
where only what B can hide is left, the pieces are kept and the place, width and share of B said
(`hidden_effect`: the centerline warns and carries it).
"""
import numpy

from .errors import SceneError
from .formula import is_constant
from .hidden import deviation, enclosers
from .piece_intervals import compile_pieces

SMOOTH = 1 / 16  # accepted: B' varies on the piece by at most this times B / min(width, Delta)
PRUNE = 1.0  # length units: failing pieces this narrow ...
STRETCH = 4.0  # ... in a stretch longer than this (length units; features.NARROW) are a fast variation, not a feature
MAX_PIECES = 1 << 15  # pieces enclosed in all (or 2 SPLIT L / (PRUNE u) on a longer rod)
SPLIT = 4  # a piece that is not accepted is cut into this many (fewer levels: each level costs about the same)
HALVES = 64  # a piece narrower than this many units in the last place of s cannot be cut usefully
HIDDEN = 2.0 ** -64  # accepted: h times what B can hide on the piece (hidden.deviation) at most this times B max(h, u)


def _enclosers(profile):
    """The enclosures of B, B' and B'' (None where a derivative's tree is too large), each (a, b) -> (low, high)."""
    found = [compile_pieces(profile.tree)]
    for order in (1, 2):
        try:
            found.append(compile_pieces(profile._tree(order)))
        except (SceneError, ValueError):  # too large, or beyond the orders the profile keeps
            found += [None] * (3 - len(found))
            break
    return found


def _spread(enclose, a, b, memo=None):
    """Width of the enclosure on each piece (inf where it is unbounded)."""
    low, high = enclose(a, b, memo)
    with numpy.errstate(invalid="ignore"):
        spread = numpy.broadcast_to(high - low, a.shape)
    return numpy.where(numpy.isfinite(spread), spread, numpy.inf)


def _accepted(profile, value, slope, bend, a, b, coarse, fine, unit):
    """Which pieces have B nearly linear at the coarse spacing (see the module's text), and on them, the
    part of B that sampling at the fine spacing can miss (hidden.deviation; inf on the others)."""
    h = b - a
    with numpy.errstate(all="ignore"):
        scale = numpy.abs(profile(numpy.concatenate([a, (a + b) / 2, b]))).reshape(3, -1).min(axis=0)
    reach = numpy.minimum(h, coarse)
    memo = {}  # B' and B'' share subtrees
    spread = _spread(slope, a, b, memo) if slope is not None else numpy.full(a.size, numpy.inf)
    ok = spread * reach <= SMOOTH * scale
    again = ~ok & (h > coarse)
    if bend is not None and again.any():  # B' varies by at most max |B''| Delta over any stretch Delta wide
        every = again.all()  # then B'' on the same pieces as B', sharing their subtrees
        low, high = bend(a, b, memo) if every else bend(a[again], b[again])
        with numpy.errstate(invalid="ignore"):
            window = numpy.broadcast_to(numpy.maximum(numpy.abs(low), numpy.abs(high)) * coarse, (int(again.sum()),))
        window = numpy.where(numpy.isfinite(window), window, numpy.inf)
        ok[again] = window * coarse <= SMOOTH * scale[again]
        spread[again] = numpy.minimum(spread[again], window)
    kinked = ~numpy.isfinite(spread)
    if kinked.any():
        ok[kinked] = _spread(value, a[kinked], b[kinked]) * (reach[kinked] / h[kinked]) <= SMOOTH * scale[kinked]
    hidden, least = numpy.full(a.size, numpy.inf), numpy.zeros(a.size)
    if ok.any():
        least[ok] = _least(value, a[ok], b[ok])
        hidden[ok] = deviation(enclosers(profile), value, a[ok], b[ok], fine, _allowed(h[ok], least[ok], unit))
    return ok, hidden, least


def _allowed(h, least, unit):
    """The deviation a piece may hide and be accepted: HIDDEN B max(h, u) / h."""
    return HIDDEN * least * numpy.maximum(h, unit) / h


def _least(value, a, b):
    """The lower end of B's enclosure on each piece (0 where it is not positive)."""
    low, _ = value(a, b)
    with numpy.errstate(invalid="ignore"):
        low = numpy.broadcast_to(low, a.shape)
    return numpy.where(low > 0, low, 0.0)


def _effect(h, hidden, least):
    """Per piece: h |dB| / (B (B - |dB|)) at the largest |dB| it can hide, the 1/B integrands' change per unit of strength."""
    with numpy.errstate(all="ignore"):
        effect = h * hidden / (least * (least - hidden))
    effect = numpy.where((least > hidden) & numpy.isfinite(effect), effect, numpy.inf)
    return numpy.where(hidden == 0, 0.0, effect)  # B a polynomial of degree below k there: nothing to hide


def _in_long_stretches(a, b, stretch):
    """Which of the sorted, equally wide pieces lie in a run of adjacent ones spanning more than `stretch`."""
    if a.size == 0:
        return numpy.zeros(0, dtype=bool)
    starts = numpy.concatenate([[True], a[1:] != b[:-1]])
    run = numpy.cumsum(starts) - 1
    first = numpy.flatnonzero(starts)
    last = numpy.append(first[1:] - 1, a.size - 1)
    return (b[last] - a[first] > stretch)[run]


def _split(a, b):
    """Each piece cut into SPLIT equal ones, in order; the outer ends kept exactly (adjacent pieces share ends)."""
    cuts = a[:, None] + (b - a)[:, None] * (numpy.arange(SPLIT + 1) / SPLIT)
    cuts[:, 0], cuts[:, -1] = a, b
    return cuts[:, :-1].reshape(-1), cuts[:, 1:].reshape(-1)


def _refused(profile, a, b, why):
    middle, width = (a + b) / 2, b - a
    raise SceneError(profile.where, f"{profile.text!r}: {profile.symbol} varies on a scale below {width:.3g} near "
                                    f"s = {middle:.9g}, which its enclosures do not resolve {why}")


def resolved_pieces(profile, length, unit, coarse, fine):
    """(a, b, hidden): the accepted pieces of [0, length], sorted (see the module's text), and what B can hide from
    sampling at the fine spacing: (sum of `_effect` over the pieces, the piece where the budget ended first or None)."""
    value, slope, bend = _enclosers(profile)
    if slope is not None and is_constant(profile._tree(1)):
        return numpy.array([0.0]), numpy.array([float(length)]), (0.0, None)
    a, b = numpy.array([0.0]), numpy.array([float(length)])
    kept_a, kept_b, spent, effect, unresolved = [], [], 0, 0.0, None
    budget = max(MAX_PIECES, int(2 * SPLIT * length / (PRUNE * unit)))  # enough to reach PRUNE u everywhere, on a long rod
    while a.size:
        spent += a.size
        smooth, hidden, least = _accepted(profile, value, slope, bend, a, b, coarse, fine, unit)
        if spent > budget and not smooth.all():
            i = int(numpy.argmin(numpy.where(smooth, numpy.inf, b - a)))
            _refused(profile, a[i], b[i], f"within {budget} pieces")
        ok = smooth & (hidden <= _allowed(b - a, least, unit))
        if spent > budget:  # only what B can hide is left: kept, and said (the centerline's estimate carries it)
            ok[:] = True
            i = int(numpy.argmax(hidden))
            unresolved = float((a[i] + b[i]) / 2), float(b[i] - a[i]), float(hidden[i] / max(least[i], 1e-300))
        effect += float(numpy.sum(_effect(b - a, hidden, least)[ok]))
        kept_a.append(a[ok])
        kept_b.append(b[ok])
        a, b, rest = a[~ok], b[~ok], _effect(b - a, hidden, least)[~ok]
        if a.size and b[0] - a[0] <= PRUNE * unit:
            fast = _in_long_stretches(a, b, STRETCH * unit)
            effect += float(numpy.sum(rest[fast & numpy.isfinite(rest)]))  # what a fast variation's pieces can hide, where known
            a, b = a[~fast], b[~fast]
        if not a.size:
            break
        stuck = b - a <= HALVES * numpy.spacing(numpy.maximum(abs(a), abs(b)))
        if stuck.any():
            i = int(numpy.flatnonzero(stuck)[0])
            _refused(profile, a[i], b[i], "in float64")
        a, b = _split(a, b)
    a, b = numpy.concatenate(kept_a), numpy.concatenate(kept_b)
    order = numpy.argsort(a)
    return a[order], b[order], (effect, unresolved)


def hidden_effect(profile, length, unit):
    """(sum over the pieces of h |dB| / (B (B - |dB|)), the unresolved piece or None): what `resolved_pieces` found
    B can hide, once `edges` decided it for this rod (0 and None for a profile without a formula, or a linear one)."""
    return profile.decided.get(("hidden", float(length), float(unit)), (0.0, None)) if hasattr(profile, "decided") else (0.0, None)


def edges(profile, length, unit, fine, coarse, coarsest):
    """Panel edges where B varies faster than the fine spacing: the edges of the accepted pieces narrower than
    `coarsest` (length units) near a piece accepted narrower than `fine`; none where there is no such piece,
    or where the profile is a function without a formula (a family's own B: nothing to enclose)."""
    if not hasattr(profile, "tree"):
        return numpy.zeros(0)
    key = ("variation edges", float(length), float(unit), float(fine), float(coarse), float(coarsest))
    if key not in profile.decided:  # the centerline, the stability's integrals and a closed rod's compliance all ask
        profile.decided[key] = _edges(profile, length, unit, fine, coarse, coarsest)
    return profile.decided[key].copy()


def _edges(profile, length, unit, fine, coarse, coarsest):
    """The edges `edges` decides, computed."""
    a, b, hidden = resolved_pieces(profile, length, unit, coarse, fine)
    profile.decided["hidden", float(length), float(unit)] = hidden
    width = b - a
    narrow = numpy.flatnonzero(width < fine)
    if narrow.size == 0:
        return numpy.zeros(0)
    centres = (a + b) / 2
    at = numpy.clip(numpy.searchsorted(centres[narrow], centres), 1, narrow.size - 1) if narrow.size > 1 else None
    if at is None:
        distance = numpy.abs(centres - centres[narrow[0]])
    else:
        distance = numpy.minimum(numpy.abs(centres - centres[narrow[at - 1]]), numpy.abs(centres - centres[narrow[at]]))
    near = (width < coarsest * unit) & (distance <= 2 * width + fine)
    found = numpy.unique(numpy.concatenate([a[near], b[near]]))
    return found[(found > 0) & (found < length)]
