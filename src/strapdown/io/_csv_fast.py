"""Vectorised CSV rendering: numeric columns to ``%.17g`` text without Python per row.

:func:`render_columns` turns float, integer and boolean columns into the bytes that
``",".join(["%.17g" % x, "%d" % i, "%s" % b, ...]) + "\n"`` gives row by row, byte
for byte, with a numba kernel (:func:`_render`): the text of the per-row Python path
of :func:`strapdown.io._csv_write.write_columns_atomic`, about ten times faster (about
65 ns per cell).

``%.17g`` of a double
---------------------
``x = M 2^e`` (from its bits) is scaled to ``y = x 10^(16 - k)`` in [10^16, 10^17)
with ``10^p`` tabulated as a double-double ``(H + L) 2^E`` (120 correct bits, from
exact integer arithmetic at import) and the product ``M H`` formed exactly
(Dekker's two-product; no FMA, no fast-math). The error of ``y`` is below
``4e-15`` (three roundings of ``2^-106 |y|``), so the 17 significant digits
``round(y)`` are exact unless the fraction of ``y`` is within that of 1/2. Near
1/2 an exact tie is recognised exactly -- ``2y = M' 5^p 2^(e' + p + 1)`` with ``M'``
odd is an odd integer iff ``e' + p + 1 = 0`` -- and rounded half to even, as Python
does (word-length quantised sensor values are full of such ties); any other
too-close call (about one double in 10^7) is not rendered by the kernel but
reported, its digits taken from Python's correctly rounded ``"%.16e" % x``
(:func:`_python_digits`), and the chunk rendered again. ``k`` starts from the
binary exponent and is corrected until ``floor(y)`` has 17 digits (around a power
of ten, where ``y`` rounds up to 10^17, the carry gives ``10^16`` at ``k + 1``).
The layout is then C's ``%g`` with precision 17: fixed notation for exponents
-4 <= k < 17, else ``d.ddde±XX``; trailing zeros and a bare point removed; ``nan``,
``inf``, ``-inf``, ``-0`` as Python prints them.

References: T. J. Dekker, "A floating-point technique for extending the available
precision", Numer. Math. 18 (1971) 224-242; ISO C11 7.21.6.1 (``%g``); D. M. Gay,
"Correctly rounded binary-decimal and decimal-binary conversions", AT&T numerical
analysis manuscript 90-10 (1990) (Python's ``dtoa.c``, the reference output).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["render_columns", "G17_WIDTH"]

#: Widest ``%.17g`` text (``-2.2250738585072014e-308``), one separator more per cell.
G17_WIDTH = 25

# 10^p for p in [_P_MIN, _P_MAX] as (H + L) 2^E, H in [1, 2); p = 16 - k covers every
# finite double (k in [-324, 308]) with a margin for the exponent corrections.
_P_MIN, _P_MAX = -300, 350


def _pow10_table() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    ps = range(_P_MIN, _P_MAX + 1)
    hi = np.empty(len(ps))
    lo = np.empty(len(ps))
    ex = np.empty(len(ps), dtype=np.int64)
    for i, p in enumerate(ps):
        num, den = (10 ** p, 1) if p >= 0 else (1, 10 ** -p)
        s = 120 - (num.bit_length() - den.bit_length())
        while True:                              # M = floor(10^p 2^s) with 120 bits
            m = (num << s) // den if s >= 0 else num // (den << -s)
            if m.bit_length() > 120:
                s -= 1
            elif m.bit_length() < 120:
                s += 1
            else:
                break
        h, low = m >> 67, m & ((1 << 67) - 1)
        hi[i] = math.ldexp(float(h), -52)        # exact: 53 bits
        lo[i] = math.ldexp(float(low), -119)
        ex[i] = 119 - s
    return hi, lo, ex


_HI, _LO, _EX = _pow10_table()
_POW2 = np.ldexp(1.0, np.arange(-64, 64))     # 2^(i - 64), the final exact scaling
_PAIRS = np.frombuffer("".join(f"{i:02d}" for i in range(100)).encode(), dtype=np.uint8)


@njit(cache=True, error_model="numpy")
def _two_prod(a: float, b: float) -> tuple[float, float]:
    """``a b = p + err`` exactly (Dekker; no FMA)."""
    p = a * b
    c = 134217729.0 * a
    ah = c - (c - a)
    al = a - ah
    c = 134217729.0 * b
    bh = c - (c - b)
    bl = b - bh
    err = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    return p, err


@njit(cache=True, error_model="numpy", inline="always")
def _digits17(bits: int, hi: np.ndarray, lo: np.ndarray, ex: np.ndarray, p_min: int,
              pow2: np.ndarray) -> tuple[int, int, bool]:
    """``(N, k, ok)``: the positive finite double with bit pattern ``bits`` is
    ``N 10^(k - 16)`` rounded to 17 digits, ``10^16 <= N < 10^17``; ``ok`` False when
    the rounding is too close to call."""
    be = (bits >> 52) & 0x7FF
    mant = bits & 0xFFFFFFFFFFFFF
    if be == 0:                                  # subnormal: x = mant 2^-1074
        m, e = math.frexp(float(mant))
        m = m * 9007199254740992.0               # m 2^53, an integer of 53 bits
        e2 = e - 53 - 1074
        kf = (e - 1 - 1074) * 0.30102999566398120
    else:                                        # x = (2^52 + mant) 2^(be - 1075)
        m = float(mant | 0x10000000000000)
        e2 = be - 1075
        kf = (be - 1023 + mant * 2.220446049250313e-16) * 0.30102999566398120
    k = int(math.floor(kf))
    moved = 0                                    # +1 / -1: the last correction of k
    n = np.int64(0)
    frac = 0.0
    for _ in range(8):
        idx = 16 - k - p_min
        ph, pl = _two_prod(m, hi[idx])
        pl += m * lo[idx]
        s = ph + pl
        pl = pl - (s - ph)
        ph = s
        sc = pow2[e2 + ex[idx] + 64]              # 2^(e2 + E): exact scaling
        yh = ph * sc
        yl = pl * sc
        if yh < 1e16 - 16.0 or yh > 1e17 + 16.0:  # clearly outside: correct k
            step = -1 if yh < 1e16 else 1
        else:                                    # yh >= 2^53: an integer
            fl = math.floor(yl)
            frac = yl - fl
            n = np.int64(yh) + np.int64(fl)      # floor(y), exact up to the error bound
            step = -1 if n < 10_000_000_000_000_000 else (
                1 if n >= 100_000_000_000_000_000 else 0)
        if step != 0:
            if moved == -step:
                # y within the error bound of 10^17 at the lower k: it rounds to 10^17,
                # i.e. 10^16 at the higher k, from either side
                return np.int64(10_000_000_000_000_000), max(k, k + step), True
            moved = step
            k += step
            continue
        if abs(frac - 0.5) < 1e-7:
            # too close to call but for an exact tie, y = n + 1/2: with x = M 2^E (M
            # odd), 2y = M 5^p 2^(E + p + 1) is an odd integer iff E + p + 1 == 0
            p = 16 - k
            if p < 0:
                return n, k, False
            big_m = mant if be == 0 else mant | 0x10000000000000
            big_e = -1074 if be == 0 else be - 1075
            while big_m & 1 == 0:
                big_m >>= 1
                big_e += 1
            if big_e + p + 1 != 0:
                return n, k, False
            n += n & 1                           # round half to even, as Python does
        elif frac > 0.5:
            n += 1
        if n >= 100_000_000_000_000_000:
            n = np.int64(10_000_000_000_000_000)
            k += 1
        return n, k, True
    return np.int64(0), k, False                 # pragma: no cover - never reached


@njit(cache=True, error_model="numpy", inline="always")
def _four(dig: np.ndarray, i: int, x: int, pairs: np.ndarray) -> None:
    """The 4 digits of ``x < 10^4`` (uint32) as ASCII at ``dig[i:i + 4]``."""
    h = x // np.uint32(100)
    lo = x - h * np.uint32(100)
    dig[i] = pairs[2 * h]
    dig[i + 1] = pairs[2 * h + 1]
    dig[i + 2] = pairs[2 * lo]
    dig[i + 3] = pairs[2 * lo + 1]


@njit(cache=True, error_model="numpy", inline="always")
def _put_g17(buf: np.ndarray, pos: int, neg: bool, n: int, k: int, dig: np.ndarray,
             pairs: np.ndarray) -> int:
    """Write ``±N 10^(k-16)`` in ``%.17g`` layout at ``buf[pos:]``; the new position.
    ``dig``: scratch, uint8 of at least 17; ``pairs``: ASCII "00".."99"."""
    buf[pos] = 45                                # '-', kept only if negative
    pos += 1 if neg else 0
    # 17 digits in short independent chains (unsigned: no floor-division fix-ups)
    u = np.uint64(n)
    top = u // np.uint64(10_000_000_000_000_000)
    rest = u - top * np.uint64(10_000_000_000_000_000)
    a = rest // np.uint64(100_000_000)
    b = rest - a * np.uint64(100_000_000)
    a32 = np.uint32(a)
    b32 = np.uint32(b)
    a1 = a32 // np.uint32(10_000)
    b1 = b32 // np.uint32(10_000)
    dig[0] = np.uint8(48) + np.uint8(top)
    _four(dig, 1, a1, pairs)
    _four(dig, 5, a32 - a1 * np.uint32(10_000), pairs)
    _four(dig, 9, b1, pairs)
    _four(dig, 13, b32 - b1 * np.uint32(10_000), pairs)
    nd = 17
    while nd > 1 and dig[nd - 1] == 48:
        nd -= 1
    # fixed-length stores (no data-dependent loops): the digits with the point after
    # digit kk (fixed notation k >= 0, or kk = 0 for d.ddde±XX), or after "0.000"
    if -4 <= k < 0:
        for i in range(6):
            buf[pos + i] = 48                    # "0.0000", the point at 1
        buf[pos + 1] = 46
        base = pos + 1 - k
        for i in range(17):
            buf[base + i] = dig[i]
        return base + nd
    fixed = 0 <= k < 17
    kk = k if fixed else 0
    for i in range(17):
        buf[pos + i + (i > kk)] = dig[i]
    buf[pos + kk + 1] = 46
    pos += nd + 1 if nd > kk + 1 else kk + 1
    if fixed:
        return pos
    return _put_exponent(buf, pos, k, pairs)


@njit(cache=True, error_model="numpy")
def _put_exponent(buf: np.ndarray, pos: int, k: int, pairs: np.ndarray) -> int:
    """``e±XX`` (at least two digits) at ``buf[pos:]``."""
    buf[pos] = 101                               # 'e'
    buf[pos + 1] = 45 if k < 0 else 43           # '-' / '+'
    pos += 2
    e = np.uint32(-k if k < 0 else k)
    if e >= 100:
        buf[pos] = np.uint8(48) + np.uint8(e // np.uint32(100))
        pos += 1
        e = e - (e // np.uint32(100)) * np.uint32(100)
    buf[pos] = pairs[2 * e]
    buf[pos + 1] = pairs[2 * e + 1]
    return pos + 2


@njit(cache=True, error_model="numpy")
def _put_int(buf: np.ndarray, pos: int, v: int, dig: np.ndarray) -> int:
    if v < 0:
        buf[pos] = 45
        pos += 1
        u = np.uint64(-(v + 1)) + np.uint64(1)   # |v|, also for the smallest int64
    else:
        u = np.uint64(v)
    nd = 0
    ten = np.uint64(10)
    while True:
        dig[nd] = np.int64(u % ten)
        u //= ten
        nd += 1
        if u == 0:
            break
    for i in range(nd - 1, -1, -1):
        buf[pos] = 48 + dig[i]
        pos += 1
    return pos


@njit(cache=True, error_model="numpy")
def _render(fvals: np.ndarray, ivals: np.ndarray, kinds: np.ndarray, cols: np.ndarray,
            ov_cell: np.ndarray, ov_n: np.ndarray, ov_k: np.ndarray, hi: np.ndarray,
            lo: np.ndarray, ex: np.ndarray, p_min: int, pow2: np.ndarray, pairs: np.ndarray,
            buf: np.ndarray, amb: np.ndarray) -> tuple[int, int]:
    """Render rows of ``fvals`` (n, nf) float64 and ``ivals`` (n, ni) int64 into ``buf``.

    Output column ``j`` is ``kinds[j]`` (0: float ``%.17g``, 1: int ``%d``, 2: bool
    ``True``/``False``) taken from column ``cols[j]`` of its array. ``ov_*``: digits of
    the too-close-to-call floats by flat cell index ``row * ncols + j`` (sorted).
    Returns ``(bytes written, number of cells still too close to call)``; those cells'
    indices are in ``amb`` (up to its size) and the buffer is then incomplete.
    """
    n = fvals.shape[0] if fvals.shape[1] else ivals.shape[0]
    fbits = fvals.view(np.int64)
    ncols = kinds.size
    dig = np.empty(20, dtype=np.uint8)
    idig = np.empty(20, dtype=np.int64)
    pos = 0
    namb = 0
    o = 0
    for r in range(n):
        for j in range(ncols):
            if j:
                buf[pos] = 44
                pos += 1
            kind = kinds[j]
            if kind == 0:
                x = fvals[r, cols[j]]
                if x != x:
                    buf[pos] = 110
                    buf[pos + 1] = 97
                    buf[pos + 2] = 110
                    pos += 3
                    continue
                neg = x < 0.0 or (x == 0.0 and math.copysign(1.0, x) < 0.0)
                a = -x if neg else x
                if a == math.inf:
                    if neg:
                        buf[pos] = 45
                        pos += 1
                    buf[pos] = 105
                    buf[pos + 1] = 110
                    buf[pos + 2] = 102
                    pos += 3
                    continue
                if a == 0.0:
                    if neg:
                        buf[pos] = 45
                        pos += 1
                    buf[pos] = 48
                    pos += 1
                    continue
                d, k, ok = _digits17(fbits[r, cols[j]] & 0x7FFFFFFFFFFFFFFF, hi, lo, ex,
                                     p_min, pow2)
                if not ok:
                    cell = r * ncols + j
                    while o < ov_cell.size and ov_cell[o] < cell:
                        o += 1
                    if o < ov_cell.size and ov_cell[o] == cell:
                        d = ov_n[o]
                        k = ov_k[o]
                    else:
                        if namb < amb.size:
                            amb[namb] = cell
                        namb += 1
                        continue
                pos = _put_g17(buf, pos, neg, d, k, dig, pairs)
            elif kind == 1:
                pos = _put_int(buf, pos, ivals[r, cols[j]], idig)
            else:
                if ivals[r, cols[j]]:
                    buf[pos] = 84
                    buf[pos + 1] = 114
                    buf[pos + 2] = 117
                    buf[pos + 3] = 101
                    pos += 4
                else:
                    buf[pos] = 70
                    buf[pos + 1] = 97
                    buf[pos + 2] = 108
                    buf[pos + 3] = 115
                    buf[pos + 4] = 101
                    pos += 5
        buf[pos] = 10
        pos += 1
    return pos, namb


def _python_digits(x: float) -> tuple[int, int]:
    """``(N, k)`` of ``abs(x)`` from Python's correctly rounded ``%.16e``."""
    text = "%.16e" % abs(float(x))
    mant, _, exp = text.partition("e")
    return int(mant.replace(".", "")), int(exp)


def render_columns(columns, chunk_rows: int = 32_768):
    """Yield the CSV rows of ``columns`` as bytes chunks (``%.17g``, ``%d``, ``True``).

    Parameters
    ----------
    columns
        Sequence of 1-D arrays of equal length: float (any width; written as the
        float64 value), integer (int64 range) or bool.
    chunk_rows
        Rows per yielded chunk.

    Yields
    ------
    memoryview
        Consecutive pieces of the text, each a whole number of lines (``\\n``). The
        buffer is reused: write (or copy) each piece before asking for the next.
    """
    arrays = [np.asarray(c) for c in columns]
    n = len(arrays[0]) if arrays else 0
    kinds = np.empty(len(arrays), dtype=np.int64)
    cols = np.empty(len(arrays), dtype=np.int64)
    fl, il = [], []
    for j, a in enumerate(arrays):
        if a.dtype.kind == "f":
            kinds[j], cols[j] = 0, len(fl)
            fl.append(a)
        elif a.dtype.kind in "iu":
            kinds[j], cols[j] = 1, len(il)
            il.append(a)
        elif a.dtype.kind == "b":
            kinds[j], cols[j] = 2, len(il)
            il.append(a)
        else:
            raise TypeError(f"column {j}: dtype {a.dtype} is not float, integer or bool")
    width = int(G17_WIDTH * len(arrays) + 1)
    buf = np.empty(min(chunk_rows, max(n, 1)) * width, dtype=np.uint8)
    amb = np.empty(min(chunk_rows, max(n, 1)) * max(len(arrays), 1), dtype=np.int64)
    empty_i = np.empty(0, dtype=np.int64)
    for lo in range(0, n, chunk_rows):
        hi = min(n, lo + chunk_rows)
        fv = np.empty((hi - lo, len(fl)), dtype=np.float64)
        for c, a in enumerate(fl):
            fv[:, c] = a[lo:hi]
        iv = np.empty((hi - lo, len(il)), dtype=np.int64)
        for c, a in enumerate(il):
            iv[:, c] = a[lo:hi]
        ov_cell, ov_n, ov_k = empty_i, empty_i, empty_i
        while True:
            size, namb = _render(fv, iv, kinds, cols, ov_cell, ov_n, ov_k, _HI, _LO, _EX,
                                 _P_MIN, _POW2, _PAIRS, buf, amb)
            if namb == 0:
                break
            cells = sorted(set(ov_cell.tolist()) | set(amb[:min(namb, amb.size)].tolist()))
            digits = [_python_digits(fv[c // len(arrays), cols[c % len(arrays)]])
                      for c in cells]
            ov_cell = np.array(cells, dtype=np.int64)
            ov_n = np.array([d for d, _ in digits], dtype=np.int64)
            ov_k = np.array([k for _, k in digits], dtype=np.int64)
        yield memoryview(buf)[:size]
