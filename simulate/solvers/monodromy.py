"""The RK4 monodromy of X' = (A(s) - lambda E) X at many lambda at once, as batched linear algebra.

An RK4 step of a linear system is a matrix, and with A sampled at the step's start, middle and end it
is a polynomial of degree 4 in lambda (E enters once per stage): S_n(lambda) = sum_k lambda^k C_nk.
The C_nk of all steps are formed together (stacked products), S_n at every lambda by one product with
the powers of lambda, and the monodromy S_{N-1} ... S_0 by a pairwise tree of stacked products: the
same RK4 steps as a loop over them, rounded in another order.

A ring (constant coefficients on its Frenet frame, which turns uniformly about e_z) is equivariant:
A(s_n + tau) = T_n A(tau) T_n^-1 with T_n the rotation of the space blocks by the turning angle s_n K,
so S_n = T_n S_0 T_n^-1 and the monodromy is T_N (T_1^-1 S_0)^N (T_N = 1: whole turns), N steps by
binary powering (about 2 log2 N products instead of N).
"""
import numpy

DEGREE = 4  # RK4's step is a polynomial of this degree in lambda
BATCH = 1 << 12  # step matrices held at once (each 9 x 9 complex)
SPACE = slice(6, 12)  # the closure integral and the multiplier: 3-vectors in space


def _times_rate(a, poly, p_rows):
    """(A - lambda E) P for P = sum_k lambda^k P_k: (steps, k + 2, n, n); E moves rows p_rows' u into p."""
    out = numpy.zeros(poly.shape[:1] + (poly.shape[1] + 1,) + poly.shape[2:])
    out[:, :-1] = a[:, None] @ poly
    out[:, 1:, p_rows] -= poly[:, :, 0:3]
    return out


def _pad(poly, degree):
    extra = degree + 1 - poly.shape[1]
    return numpy.concatenate([poly, numpy.zeros(poly.shape[:1] + (extra,) + poly.shape[2:])], axis=1) if extra else poly


def step_polynomials(start, middle, end, h):
    """C_nk of the RK4 steps S_n(lambda) = sum_k lambda^k C_nk: (steps, 5, n, n); A at each step's ends and middle."""
    steps, n = start.shape[0], start.shape[1]
    identity = numpy.broadcast_to(numpy.eye(n), (steps, 1, n, n))
    p_rows = slice(3, 6)
    k1 = _times_rate(start, identity, p_rows)
    k2 = _times_rate(middle, _pad(identity, 1) + h / 2 * k1, p_rows)
    k3 = _times_rate(middle, _pad(identity, 2) + h / 2 * k2, p_rows)
    k4 = _times_rate(end, _pad(identity, 3) + h * k3, p_rows)
    total = _pad(k1, DEGREE) + 2 * _pad(k2, DEGREE) + 2 * _pad(k3, DEGREE) + k4
    return _pad(identity, DEGREE) + h / 6 * total


def at(polynomials, lam):
    """S(lambda) at each lambda: (lambdas, steps, ...) complex, the powers' real and imaginary parts as two real products."""
    powers = lam[:, None] ** numpy.arange(DEGREE + 1)[None, :]
    shape = polynomials.shape
    flat = numpy.moveaxis(polynomials, 1, 0).reshape(DEGREE + 1, -1)
    out = numpy.empty((lam.size, flat.shape[1]), dtype=complex)
    out.real = numpy.ascontiguousarray(powers.real) @ flat
    out.imag = numpy.ascontiguousarray(powers.imag) @ flat
    return out.reshape((lam.size, shape[0]) + shape[2:])


def compact(polynomials):
    """The 9 x 9 part Z = [[a, g], [f, e]] of steps S = [[a, 0, g], [f, 1, e], [0, 0, 1]] (blocks u and p, the
    closure integral c, the multiplier mu): c feeds nothing and mu is constant, so Z composes the steps."""
    kept = list(range(6)) + [9, 10, 11]
    return numpy.ascontiguousarray(polynomials[..., :9, :][..., kept])


def compose(later, earlier):
    """Z of S_later S_earlier from the two Z (stacked): a2 a1, a2 g1 + g2, f2 a1 + f1, f2 g1 + e1 + e2."""
    out = later[..., :, :6] @ earlier[..., :6, :]
    out[..., :6, 6:] += later[..., :6, 6:]
    out[..., 6:, :] += earlier[..., 6:, :]
    out[..., 6:, 6:] += later[..., 6:, 6:]
    return out


def ordered_product(matrices):
    """Z of S_{N-1} ... S_0 over axis 1 of (batch, N, 9, 9), by pairwise stacked compositions."""
    while matrices.shape[1] > 1:
        odd = matrices[:, -1:] if matrices.shape[1] % 2 else None
        paired = compose(matrices[:, 1::2], matrices[:, 0:matrices.shape[1] - 1:2])
        matrices = paired if odd is None else numpy.concatenate([paired, odd], axis=1)
    return matrices[:, 0]


def power(matrices, exponent):
    """matrices ** exponent (stacked), by binary powering."""
    result, base = None, matrices
    while exponent:
        if exponent & 1:
            result = base if result is None else base @ result
        exponent >>= 1
        if exponent:
            base = base @ base
    return result


def monodromy(system, lam, h):
    """Z (compact) of X(L) for X(0) = 1 of X' = (A - lambda E) X by RK4, A at 2 N + 1 points (steps' ends and
    middles): (lambdas, 9, 9)."""
    steps = (system.shape[0] - 1) // 2
    polynomials = compact(step_polynomials(system[0:-1:2], system[1::2], system[2::2], h))
    chunk = max(1, BATCH // steps)
    return numpy.concatenate([ordered_product(at(polynomials, lam[i:i + chunk])) for i in range(0, lam.size, chunk)])


def rotation_of_space(rotation, n=12):
    """T: the rotation on the closure and multiplier blocks (rows and columns 6..11), 1 on (u, p)."""
    t = numpy.eye(n)
    t[6:9, 6:9] = rotation
    t[9:12, 9:12] = rotation
    return t


def ring_monodromy(system, lam, h, first_turn):
    """The RK4 monodromy of an equivariant system (a ring): (T_1^-1 S_0)^N; first_turn is T_1's rotation in space."""
    steps = (system.shape[0] - 1) // 2
    polynomials = step_polynomials(system[0:1], system[1:2], system[2:3], h)
    back = rotation_of_space(first_turn.T)
    return compact(power(back @ at(polynomials, lam)[:, 0], steps))
