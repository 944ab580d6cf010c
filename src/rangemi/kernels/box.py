"""Algorithm 2 for uniform (box) noise, integrated exactly between its kinks.

Only arrays and scalars; :mod:`rangemi.kernels.distorted` calls it from its
per-cell step when ``params[MODE]`` is :data:`EXACT_BOX`. Lengths in any one
unit (the tables' unit), rates per that unit.

Why a second quadrature
-----------------------
Uniform noise ``f_N = c = 1/(2Δ)`` on ``[-Δ, Δ]`` jumps at ``±Δ`` by its full
height, so ``f_Z`` has a kink at every cell boundary ± Δ and vanishes like
``s`` at the edges of its support (``φ(f) = f ln f`` like ``s ln s``). The
node grid's trapezoid sum resolves that only to ``O(step²)``, which needs a
step of ~1/128 of a cell for 1e-4 of the MI. But box noise needs no
convolution at all: ``f_Z(z) = c [F_R(z + Δ) − F_R(z − Δ)]`` with ``F_R`` the
range CDF, piecewise exponential in closed form. So the window integrals of
the recursion are done by adaptive quadrature between all the points where
``f_Z`` can be non-smooth, with ``f_Z`` exact at every quadrature point.

The window
----------
For the beam entering cell ``a`` (rate ``λ``, width ``w``, ``p = e^{-λw}``;
``b`` the line behind it), on ``z ∈ [-Δ, w + Δ]``:

* ``P(z) = p f_{Z_b}(z − w) = p c F_b(z − w + Δ)`` (zero below ``z = w − Δ``),
* ``E(z) = c (e^{-λ lo} − e^{-λ hi})`` with ``lo = max(z − Δ, 0)``,
  ``hi = min(z + Δ, w)`` (zero where ``hi <= lo``): the cell's own mass seen
  by the box,
* ``f_{Z_a} = E + P``,

and the recursion needs ``W_k = ∫ z^k [φ(P) − φ(E + P)] dz`` and
``V_k = ∫ z^k E dz`` (:func:`rangemi.kernels.distorted._advance`). ``F_b`` on
``[0, 2Δ]`` comes from the cells behind, kept in ``work`` as a stack (row 0
widths, row 1 rates; index 0 is ``b``), ending at a wall (rate ``inf``) or
once they reach ``2Δ``. Breakpoints: ``-Δ``, ``Δ``, ``w ± Δ`` and
``w − Δ + o_j`` for each start ``o_j < 2Δ`` of a cell behind; between them
``E`` and ``P`` are smooth (exponentials, all starting at the piece's left
end). Each piece is cut into parts of widths ``16, 32, 64, ... / r`` (``r`` its
fastest rate), so that no feature narrower than the piece goes unseen, and
each part is integrated by adaptive Gauss–Kronrod 15/7 (bisection until the
7-point rule agrees with the 15-point one to :data:`_RTOL` of the part's
absolute integral; row 3 of ``work`` is the stack of parts). A part where
``f`` or ``P`` vanishes at an end (the edges of the support, where ``P``
starts to rise) behaves like ``s ln s`` there and is integrated in ``t`` with
``z = a + (b − a) t³(10 − 15t + 6t²)``.

Cost: ~(4 + cells within 2Δ) pieces × 15 points × (2 ``exp`` + 2 ``ln``)
and their parts per partly free cell and beam: ~3 µs per cell·beam on the
benchmark map with Δ one cell wide (the node grid at its ``Δ/64`` step: 1.2
µs), for a result within ~2e-8 instead of ~3e-4.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import borrowing_jit, jit
from .fastlog import xlogx
from .params import STEP, STEPS

__all__ = [
    "BISECTION_COLUMNS",
    "ENTROPY_FLOOR",
    "GAUSS_WEIGHTS",
    "KRONROD_NODES",
    "KRONROD_WEIGHTS",
    "MAX_SEEDS",
    "MAX_SPLITS",
    "MIN_PART",
    "SEED_EFOLDS",
    "box_capacity",
    "box_near",
    "box_piece",
    "box_push",
    "box_start",
    "box_start_empty",
    "keep_splitting",
    "kronrod_point",
    "pop_part",
    "seed_parts",
    "split_part",
]


#: Gauss–Kronrod 15/7 on [-1, 1] (QUADPACK's dqk15): nodes 0..7 (the last is 0),
#: Kronrod weights, and the Gauss weights of the odd nodes 1, 3, 5, 7 (the inner API of
#: the box kernels, shared with :mod:`.box_cut`)
KRONROD_NODES = np.array(
    [
        0.991455371120812639206854697526329,
        0.949107912342758524526189684047851,
        0.864864423359769072789712788640926,
        0.741531185599394439863864773280788,
        0.586087235467691130294144845693013,
        0.405845151377397166906606412076961,
        0.207784955007898467600689403773245,
        0.0,
    ]
)
KRONROD_WEIGHTS = np.array(
    [
        0.022935322010529224963732008058970,
        0.063092092629978553290700663189204,
        0.104790010322250183839876322541518,
        0.140653259715525918745189590510238,
        0.169004726639267902826583426598550,
        0.190350578064785409913256402421014,
        0.204432940075298892414161999234649,
        0.209482141084727828012999174891714,
    ]
)
GAUSS_WEIGHTS = np.array(
    [
        0.0,
        0.129484966168869693270611432679082,
        0.0,
        0.279705391489276667901467771423780,
        0.0,
        0.381830050505118944950369775488975,
        0.0,
        0.417959183673469387755102040816327,
    ]
)
#: error asked of the 7-point Gauss rule on each part, relative to the part's
#: absolute integral; the 15-point Kronrod result kept is far better than that
#: (lines of ~1 m cells, Δ from 0.25 to 4 m: within 2e-8 of a refined brute force)
_RTOL = 1e-6
#: first part of a piece, in e-folds of its fastest exponential (15 Kronrod
#: points integrate e^{-16t} on [0, 1] to 2e-13)
SEED_EFOLDS = 16.0
#: ...or to this fraction of the entropy density near the cell (parts that
#: hardly contribute)
ENTROPY_FLOOR = 1e-9
#: rows of ``work``: the stack of cells behind, the breakpoints, the bisection stack
_WID, _RATE, _BP, _TODO = 0, 1, 2, 3
#: most parts :func:`seed_parts` cuts a piece into, and the width (in the piece's ``t``
#: in ``[0, 1]``) at or below which a part is no longer bisected: a part is halved at
#: most ``MAX_SPLITS`` times, so the depth-first stack never holds more than
#: ``MAX_SEEDS + MAX_SPLITS`` parts
MAX_SEEDS = 40
MAX_SPLITS = 47
MIN_PART = 2.0**-MAX_SPLITS
#: columns the bisection stack needs (three per part, and one spare part should the
#: rounding of the midpoints allow one more halving); the tables' scratch has them
BISECTION_COLUMNS = 3 * (MAX_SEEDS + MAX_SPLITS + 1)


@jit(inline="always")
def seed_parts(work, row, r, span, left, right):
    """Seed the bisection stack (row ``row`` of ``work``, triples ``t_lo, t_hi,
    mapped``) with parts of a piece of length ``span`` growing from its left end
    (widths 1, 2, 4, ... x :data:`SEED_EFOLDS` ``/ r``, ``r`` its fastest rate;
    one part if ``r * span`` is small; at most :data:`MAX_SEEDS`, the last one
    reaching the end), so that no feature narrower than the piece goes unseen.
    The parts touching a vanishing end (``left``/``right``) are mapped. Returns
    the stack's height. Inner API of the box kernels."""
    top = 0
    t_hi = 1.0
    if r * span > SEED_EFOLDS:
        t_hi = SEED_EFOLDS / (r * span)
    t_lo = 0.0
    while True:
        if t_hi > 1.0 or top + 1 >= MAX_SEEDS:
            t_hi = 1.0
        work[row, np.uint64(3 * top)] = t_lo
        work[row, np.uint64(3 * top + 1)] = t_hi
        mapped = (left and t_lo == 0.0) or (right and t_hi == 1.0)
        work[row, np.uint64(3 * top + 2)] = 1.0 if mapped else 0.0
        top += 1
        if t_hi >= 1.0:
            break
        t_lo, t_hi = t_hi, t_hi + 2.0 * (t_hi - t_lo)
    return top


@jit(inline="always")
def split_part(work, row, top, left, right):
    """Replace the part at ``top`` of the bisection stack (row ``row`` of
    ``work``) by its two halves; a mapped part splits into a mapped end and a
    plain middle. Returns the new height. Inner API of the box kernels."""
    ta = work[row, np.uint64(3 * top)]
    tb = work[row, np.uint64(3 * top + 1)]
    flag = work[row, np.uint64(3 * top + 2)]
    m = 0.5 * (ta + tb)
    work[row, np.uint64(3 * top)] = m
    work[row, np.uint64(3 * top + 1)] = tb
    work[row, np.uint64(3 * top + 2)] = flag if (right and tb == 1.0) else 0.0
    work[row, np.uint64(3 * top + 3)] = ta
    work[row, np.uint64(3 * top + 4)] = m
    work[row, np.uint64(3 * top + 5)] = flag if (left and ta == 0.0) else 0.0
    return top + 2


@jit(inline="always")
def pop_part(work, row, top):
    """The part at ``top`` of the bisection stack (row ``row`` of ``work``):
    ``(t_lo, t_hi, mapped)``. Inner API of the box kernels."""
    ta = work[row, np.uint64(3 * top)]
    tb = work[row, np.uint64(3 * top + 1)]
    return ta, tb, work[row, np.uint64(3 * top + 2)] != 0.0


@jit(inline="always")
def keep_splitting(err, tol, ta, tb):
    """Whether the part ``[ta, tb]`` with error estimate ``err`` is bisected:
    it misses ``tol`` and is wider than :data:`MIN_PART` (so the stack always has
    room: :data:`BISECTION_COLUMNS`). Inner API of the box kernels."""
    return err > tol and tb - ta > MIN_PART


@jit(inline="always")
def kronrod_point(i, za, span, mapped):
    """Node ``i`` (0..14) of the 15-point Kronrod rule on ``[za, za + span]``:
    ``(z, jac, w_kronrod, w_kronrod − w_gauss)``, weights on ``[-1, 1]`` (the
    caller halves its sums). With ``mapped`` the nodes cluster at both ends,
    ``z = za + span g(t)``, ``g(t) = t³(10 − 15t + 6t²)``: an integrand like
    ``s ln s`` at an end becomes ``t⁵ ln t`` there. Inner API of the box kernels."""
    q = i if i < 8 else i - 8  # nodes x_0..x_7 (x_7 = 0), then -x_0..-x_6
    t = 0.5 + 0.5 * (KRONROD_NODES[q] if i < 8 else -KRONROD_NODES[q])
    if mapped:
        u = 1.0 - t
        z = za + span * t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
        jac = span * 30.0 * t * t * u * u
    else:
        z = za + span * t
        jac = span
    wk = KRONROD_WEIGHTS[q]
    return z, jac, wk, wk - GAUSS_WEIGHTS[q]


def box_capacity(half_width_cells):
    """Stack entries needed for lines traced across a grid of unit cells.

    A straight line crosses at most ``~1.74 L + 3`` unit cells over a length
    ``L`` (3-D; 2-D ``1.42 L + 2``); the stack holds the cells within
    ``2Δ``, plus the current one and a wall.
    """
    return int(math.ceil(2.0 * (2.0 * half_width_cells))) + 8


@jit(inline="always")
def box_start(work):
    """The stack of a beam aimed into a wall: one wall entry. Returns the count."""
    work[_WID, 0] = 0.0
    work[_RATE, 0] = math.inf
    return 1


@jit(inline="always")
def box_start_empty(work):
    """The stack of a beam with nothing beyond (a no-return end, :mod:`.distorted_range`):
    one free cell without end (``F_R = 0`` beyond). Returns the count."""
    work[_WID, 0] = 1e300
    work[_RATE, 0] = 0.0
    return 1


@borrowing_jit
def box_push(work, count, lam, w, two_delta):
    """Put cell ``(lam, w)`` on top of the stack (it becomes ``b`` of the next
    cell) and drop what lies beyond ``2Δ``. Returns the new count.

    A free cell on top of a free cell merges with it (exactly: ``F`` is flat
    on both).
    """
    if lam == 0.0 and count > 0 and work[_RATE, 0] == 0.0:
        work[_WID, 0] += w
    else:
        cap = work.shape[1]
        n = count if count < cap else cap - 1
        for j in range(n, 0, -1):
            ju = np.uint64(j)
            work[_WID, ju] = work[_WID, ju - np.uint64(1)]
            work[_RATE, ju] = work[_RATE, ju - np.uint64(1)]
        work[_WID, 0] = w
        work[_RATE, 0] = lam
        count = n + 1
    # keep the cells that start before 2Δ (the first one reaching it ends the stack)
    o = 0.0
    for j in range(count):
        ju = np.uint64(j)
        if work[_RATE, ju] == math.inf:
            return j + 1
        o += work[_WID, ju]
        if o >= two_delta:
            return j + 1
    return count


@jit(inline="always")
def _parts(z, lam, w, delta, c, pc, behind, wall, Fj, Sj, rj, oj):
    """``(E, P)`` at ``z`` (see the module notes); ``P`` from stack cell
    ``j`` (start ``oj``, rate ``rj``, CDF ``Fj`` and survival ``Sj`` there)."""
    lo = z - delta
    if lo < 0.0:
        lo = 0.0
    hi = z + delta
    if hi > w:
        hi = w
    ev = 0.0
    if hi > lo:
        ev = c * math.exp(-lam * lo) * -math.expm1(-lam * (hi - lo))
    pv = 0.0
    if wall:
        pv = pc * (Fj + Sj)
    elif behind:
        pv = pc * (Fj + Sj * -math.expm1(-rj * (z - w + delta - oj)))
    return ev, pv


@jit(inline="always")
def _integrand(z, lam, w, delta, c, pc, behind, wall, Fj, Sj, rj, oj):
    """``(φ(P) − φ(E + P), E)`` at ``z``."""
    ev, pv = _parts(z, lam, w, delta, c, pc, behind, wall, Fj, Sj, rj, oj)
    return xlogx(pv) - xlogx(ev + pv), ev


@jit(inline="always")
def _gk15(za, zb, mapped, k, lam, w, delta, c, pc, behind, wall, Fj, Sj, rj, oj):
    """Kronrod sums of ``(Δφ, E) z^m`` (m = 0..2) over ``[za, zb]``, an error
    estimate of the ``z^k`` ones (|Kronrod − Gauss|) and the Kronrod sum of
    their absolute values (nodes: :func:`kronrod_point`)."""
    span = zb - za
    s0 = s1 = s2 = e0 = e1 = e2 = 0.0
    gs = ge = ab = 0.0
    for i in range(15):
        z, jac, wk, wd = kronrod_point(i, za, span, mapped)
        dphi, ev = _integrand(z, lam, w, delta, c, pc, behind, wall, Fj, Sj, rj, oj)
        dphi *= jac
        ev *= jac
        zk = 1.0 if k == 0 else (z if k == 1 else z * z)
        s0 += wk * dphi
        s1 += wk * dphi * z
        s2 += wk * dphi * z * z
        e0 += wk * ev
        e1 += wk * ev * z
        e2 += wk * ev * z * z
        gs += wd * dphi * zk
        ge += wd * ev * zk
        ab += wk * (abs(dphi) + abs(ev)) * abs(zk)
    err = 0.5 * (abs(gs) + abs(ge))
    return 0.5 * s0, 0.5 * s1, 0.5 * s2, 0.5 * e0, 0.5 * e1, 0.5 * e2, err, 0.5 * ab


@borrowing_jit
def box_piece(work, count, params, lam, w, dimension):
    """Window integrals of one partly free cell (rate ``0 < lam < inf``, width ``w``).

    Returns ``(p, λw, W0, W1, W2, V0, V1, V2)`` for
    :func:`rangemi.kernels.distorted._advance`; the stack in ``work`` (``count``
    entries) describes the line behind the cell.
    """
    dr = params[STEP]
    delta = params[STEPS] * dr
    c = 0.5 / delta
    x = lam * w
    p = math.exp(-x)
    pc = p * c
    # ---- breakpoints (row _BP): -Δ, then w - Δ + o_j and Δ merged, then w + Δ
    cap = work.shape[1]
    nb = 0
    work[_BP, 0] = -delta
    nb = 1
    d_in = False  # Δ inserted yet
    o = 0.0
    for j in range(count):
        ju = np.uint64(j)
        if o >= 2.0 * delta:
            break
        z = w - delta + o
        if not d_in and delta <= z:
            if delta < z and delta > work[_BP, np.uint64(nb - 1)]:
                work[_BP, np.uint64(nb)] = delta
                nb += 1
            d_in = True
        if z > work[_BP, np.uint64(nb - 1)] and nb < cap - 2:
            work[_BP, np.uint64(nb)] = z
            nb += 1
        if work[_RATE, ju] == math.inf:
            break
        o += work[_WID, ju]
    if not d_in and delta > work[_BP, np.uint64(nb - 1)] and delta < w + delta:
        work[_BP, np.uint64(nb)] = delta
        nb += 1
    work[_BP, np.uint64(nb)] = w + delta
    nb += 1
    # ---- integrate piece by piece (adaptive Gauss–Kronrod), walking the
    # stack with x = z - w + Δ
    k = dimension - 1
    # a part is done when |Kronrod − Gauss| <= _RTOL of its own absolute
    # integral, or below ENTROPY_FLOOR of the entropy density near the cell
    # (c |ln c| (2Δ)^k per unit length)
    floor = ENTROPY_FLOOR * c * (1.0 + abs(math.log(c))) * max(1.0, (2.0 * delta) ** k)
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    e0 = 0.0
    e1 = 0.0
    e2 = 0.0
    j = 0  # stack cell containing x
    oj = 0.0  # its start
    Sj = 1.0  # survival at its start
    Fj = 0.0  # CDF at its start
    for i in range(nb - 1):
        za = work[_BP, np.uint64(i)]
        zb = work[_BP, np.uint64(i + 1)]
        if zb <= za:
            continue
        xm = 0.5 * (za + zb) - w + delta
        # advance the stack cell to the one holding the piece
        while j < count - 1 and work[_RATE, np.uint64(j)] != math.inf:
            wj = work[_WID, np.uint64(j)]
            if xm < oj + wj:
                break
            rj = work[_RATE, np.uint64(j)]
            Fj += Sj * -math.expm1(-rj * wj)
            Sj *= math.exp(-rj * wj)
            oj += wj
            j += 1
        rj = work[_RATE, np.uint64(j)]
        behind = xm > 0.0
        wall = behind and rj == math.inf
        # does f or P vanish at an end of the piece (while not inside)? Then
        # the integrand behaves like s ln s there: cluster the nodes
        ea, pa = _parts(za, lam, w, delta, c, pc, behind, wall, Fj, Sj, rj, oj)
        eb, pb = _parts(zb, lam, w, delta, c, pc, behind, wall, Fj, Sj, rj, oj)
        em, pm = _parts(0.5 * (za + zb), lam, w, delta, c, pc, behind, wall, Fj, Sj, rj, oj)
        left = (ea + pa == 0.0 or pa == 0.0 < pm) and em + pm > 0.0
        right = eb + pb == 0.0 and em + pm > 0.0
        # every exponential of the piece starts at its left end: seed the
        # bisection with parts growing geometrically from 1/r (r the fastest
        # rate), so that no feature narrower than the piece goes unseen
        span = zb - za
        r = 0.0
        if za >= delta or zb <= w - delta:  # E varies (lo or hi moves)
            r = lam
        if behind and not wall and rj > r:
            r = rj
        top = seed_parts(work, _TODO, r, span, left, right)
        # bisect until each part meets its tolerance
        while top > 0:
            top -= 1
            ta, tb, mapped = pop_part(work, _TODO, top)
            a = za + span * ta
            b = za + span * tb
            r0, r1, r2, v0, v1, v2, err, ab = _gk15(
                a, b, mapped, k, lam, w, delta, c, pc, behind, wall, Fj, Sj, rj, oj
            )
            if keep_splitting(err, _RTOL * ab + floor * (b - a), ta, tb):
                top = split_part(work, _TODO, top, left, right)
                continue
            s0 += r0
            s1 += r1
            s2 += r2
            e0 += v0
            e1 += v1
            e2 += v2
    return p, x, s0, s1, s2, e0, e1, e2


@jit(inline="always")
def _near_gk15(za, zb, mapped, oj, Fj, Sj, rj, delta):
    """Kronrod sum of ``q(t) = (Δ − t) F (−ln F)`` over ``[za, zb]`` (stack cell
    ``j``: ``F = Fj + Sj (1 − e^{-rj (t − oj)})``), ``|Kronrod − Gauss|`` and the
    Kronrod sum of ``|q|``; ``mapped`` clusters the nodes at the ends (where ``F``
    vanishes, ``q ~ t ln t``; :func:`kronrod_point`)."""
    span = zb - za
    s = 0.0
    g = 0.0
    for i in range(15):
        z, jac, wk, wd = kronrod_point(i, za, span, mapped)
        e = math.exp(-rj * (z - oj))
        tail = Sj * e  # 1 - F
        f = Fj + Sj * -math.expm1(-rj * (z - oj))
        v = 0.0
        if f > 0.0:
            info = -math.log1p(-tail) if tail < 0.5 else -math.log(f)
            v = (delta - z) * f * info * jac
        s += wk * v
        g += wd * v
    return 0.5 * s, 0.5 * abs(g), 0.5 * abs(s)


@borrowing_jit
def box_near(work, count, params):
    """The 2-D term of readings ``z < 0`` for uniform noise (``c = 1/2Δ``).

    ``2∫_{-Δ}^0 |z| [G − φ(f_Z)] dz`` (:func:`rangemi.kernels.distorted._near_grid`)
    is, for box noise (``f_Z(z) = c F_R(z + Δ)`` and ``G(z) = c ln c F_R(z + Δ)``
    below 0), ``2c ∫_0^Δ (Δ − t) F_R(t) (−ln F_R(t)) dt`` with ``F_R`` the range
    CDF of the beam from the start: the stack in ``work`` (``count`` entries;
    index 0 the cell the beam starts in). Adaptive Gauss–Kronrod 15/7 on each
    stack cell within ``Δ`` (parts seeded as in :func:`box_piece`; free cells
    in closed form).
    """
    dr = params[STEP]
    delta = params[STEPS] * dr
    c = 0.5 / delta
    floor = ENTROPY_FLOOR * delta
    total = 0.0
    oj = 0.0
    Fj = 0.0
    Sj = 1.0
    for j in range(count):
        if oj >= delta:
            break
        ju = np.uint64(j)
        rj = work[_RATE, ju]
        if rj == math.inf:
            break  # F = 1 beyond a wall
        wj = work[_WID, ju]
        za = oj
        zb = oj + wj
        if zb > delta:
            zb = delta
        if rj == 0.0:
            if Fj > 0.0 and Fj < 1.0:
                total += Fj * -math.log(Fj) * 0.5 * ((delta - za) ** 2 - (delta - zb) ** 2)
        elif zb > za:
            left = Fj == 0.0
            span = zb - za
            top = seed_parts(work, _TODO, rj, span, left, False)
            while top > 0:
                top -= 1
                ta, tb, mapped = pop_part(work, _TODO, top)
                a = za + span * ta
                b = za + span * tb
                v, err, ab = _near_gk15(a, b, mapped, oj, Fj, Sj, rj, delta)
                if keep_splitting(err, _RTOL * ab + floor * (b - a), ta, tb):
                    top = split_part(work, _TODO, top, left, False)
                    continue
                total += v
        Fj += Sj * -math.expm1(-rj * wj)
        Sj *= math.exp(-rj * wj)
        oj += wj
    return 2.0 * c * total
