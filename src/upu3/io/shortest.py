"""Floats as their shortest round-trip text, the text of Python's ``repr``, compiled.

The CSV files upu3 writes hold each float as ``repr(value)``: the fewest significant
digits that read back to the same double (and of those, the nearest to it), in fixed
notation when the decimal exponent lies in ``-4 <= e < 16``, else as ``1.5e-07``. In
Python that costs about a microsecond a value; here the same text is computed by numba
for a whole block of rows at once (:func:`format_rows`), in a quarter of a microsecond a
value or less (six times faster than ``float.__repr__`` on the same loaded machine).

The digits are Ryu's (Ulf Adams, "Ryu: fast float-to-string conversion", PLDI 2018,
doi:10.1145/3192366.3192369; the reference implementation's ``d2s.c``, whose steps the
function :func:`_shortest_digits` follows one by one): the interval of decimals that round
to the double is scaled by a power of five held to 125 bits, the digits of its bounds
dropped while the bounds still differ, ties broken to even. Its 128-bit products are
written with 32-bit halves of 64-bit unsigned integers (numba has no 128-bit type). The
layout of the text (where the point goes, ``e+16``, ``-0.0``, ``nan``, ``inf``) is
CPython's ``float_repr_style = 'short'`` (``PyOS_double_to_string(x, 'r', 0,
Py_DTSF_ADD_DOT_0)``). ``tests/io/test_shortest.py`` holds the result to ``repr`` bit
for bit.

numba is imported on the first call (``import upu3`` stays light) and the compiled code
is cached, as the kernel's.
"""

from __future__ import annotations

import threading

import numpy as np

# The longest text of one double: "-2.2250738585072014e-308" (24 characters).
MAX_CHARS = 24
_POW5_BITS = 125  # bits of each power of five (and of each inverse) in the tables
_INVERSE_COUNT = 342  # 5^-q for q = 0 .. 341 (doubles with e2 >= 0)
_POWER_COUNT = 326  # 5^i for i = 0 .. 325 (doubles with e2 < 0)

_compiled: dict[str, object] = {}
_lock = threading.Lock()


def _pow5bits(e):
    """ceil(log2(5^e)) for e >= 1 (and 1 for e = 0), valid for 0 <= e <= 3528."""
    return ((e * 1217359) >> 19) + 1


def _log10_pow2(e):
    """floor(log10(2^e)) for 0 <= e <= 1650."""
    return (e * 78913) >> 18


def _log10_pow5(e):
    """floor(log10(5^e)) for 0 <= e <= 2620."""
    return (e * 732923) >> 20


def tables() -> tuple[np.ndarray, np.ndarray]:
    """Ryu's tables, exact (Python integers), as (low 64 bits, high 64 bits) rows of uint64:
    ``inverse[q] = floor(2^(pow5bits(q) - 1 + 125) / 5^q) + 1`` and
    ``power[i] = floor(5^i / 2^(pow5bits(i) - 125))`` (``5^i`` to its top 125 bits)."""
    mask = (1 << 64) - 1
    inverse = np.empty((_INVERSE_COUNT, 2), dtype=np.uint64)
    for q in range(_INVERSE_COUNT):
        value = (1 << (_pow5bits(q) - 1 + _POW5_BITS)) // 5**q + 1
        inverse[q] = value & mask, value >> 64
    power = np.empty((_POWER_COUNT, 2), dtype=np.uint64)
    for i in range(_POWER_COUNT):
        five = 5**i
        shift = five.bit_length() - _POW5_BITS
        value = five >> shift if shift >= 0 else five << -shift
        power[i] = value & mask, value >> 64
    return inverse, power


# The functions below are compiled by numba (every integer a uint64 where Ryu's is one:
# numba would turn a mix of signed and unsigned 64-bit integers into floats).
_U0, _U1, _U2, _U4, _U5, _U10 = (np.uint64(k) for k in (0, 1, 2, 4, 5, 10))
_U32 = np.uint64(32)
_U52 = np.uint64(52)
_LOW32 = np.uint64(0xFFFFFFFF)
_MANTISSA = np.uint64((1 << 52) - 1)
_HIDDEN = np.uint64(1 << 52)
_SIGN = np.uint64(1 << 63)
_EXPONENT_ALL = np.int64(0x7FF)


def _mul_shift(m, low, high, shift):
    """``(m * (high 2^64 + low)) >> shift`` to 64 bits, for m < 2^55 and
    64 < shift < 128 (Ryu's ``mulShift64``), by 32-bit halves."""
    m_lo, m_hi = m & _LOW32, m >> _U32
    # m * low: only its upper 64 bits count.
    a_lo, a_hi = low & _LOW32, low >> _U32
    p00, p01, p10, p11 = m_lo * a_lo, m_lo * a_hi, m_hi * a_lo, m_hi * a_hi
    middle = (p00 >> _U32) + (p01 & _LOW32) + (p10 & _LOW32)
    upper0 = p11 + (p01 >> _U32) + (p10 >> _U32) + (middle >> _U32)
    # m * high, as 128 bits (low1, high1).
    b_lo, b_hi = high & _LOW32, high >> _U32
    q00, q01, q10, q11 = m_lo * b_lo, m_lo * b_hi, m_hi * b_lo, m_hi * b_hi
    middle = (q00 >> _U32) + (q01 & _LOW32) + (q10 & _LOW32)
    low1 = (middle << _U32) | (q00 & _LOW32)
    high1 = q11 + (q01 >> _U32) + (q10 >> _U32) + (middle >> _U32)
    total = upper0 + low1
    if total < upper0:
        high1 += _U1
    distance = np.uint64(shift - 64)
    return (high1 << (np.uint64(64) - distance)) | (total >> distance)


def _pow5_factor(value):
    """How many times 5 divides ``value`` (> 0)."""
    count = 0
    while value % _U5 == _U0:
        value //= _U5
        count += 1
    return count


def _shortest_digits(bits, inverse, power):
    """The shortest decimal ``digits * 10^exponent`` that reads back to the positive
    finite double whose bits are ``bits``, the nearest such (ties to even): Ryu's
    ``d2d`` (steps 1 to 4 of d2s.c), with the trailing zeros then moved into the
    exponent. Returns (digits, exponent)."""
    ieee_mantissa = bits & _MANTISSA
    ieee_exponent = np.int64(bits >> _U52)
    if ieee_exponent == 0:
        e2 = np.int64(1 - 1023 - 52 - 2)
        m2 = ieee_mantissa
    else:
        e2 = ieee_exponent - np.int64(1023 + 52 + 2)
        m2 = _HIDDEN | ieee_mantissa
    accept_bounds = (m2 & _U1) == _U0  # an even mantissa: the interval's ends read back to it
    mv = _U4 * m2
    mm_shift = _U1 if (ieee_mantissa != _U0 or ieee_exponent <= 1) else _U0
    vm_trailing_zeros = False
    vr_trailing_zeros = False
    # Step 3: the interval (mm, mv, mp) = 4 m2 + (-1 - mm_shift, 0, 2), scaled to 10^e10.
    if e2 >= 0:
        q = _log10_pow2(e2) - (1 if e2 > 3 else 0)
        e10 = q
        shift = -e2 + q + _POW5_BITS + _pow5bits(q) - 1
        low, high = inverse[q, 0], inverse[q, 1]
        vr = _mul_shift(mv, low, high, shift)
        vp = _mul_shift(mv + _U2, low, high, shift)
        vm = _mul_shift(mv - _U1 - mm_shift, low, high, shift)
        if q <= 21:
            # At most one of mp, mv and mm is a multiple of 5.
            if mv % _U5 == _U0:
                vr_trailing_zeros = _pow5_factor(mv) >= q
            elif accept_bounds:
                vm_trailing_zeros = _pow5_factor(mv - _U1 - mm_shift) >= q
            elif _pow5_factor(mv + _U2) >= q:
                vp -= _U1
    else:
        q = _log10_pow5(-e2) - (1 if -e2 > 1 else 0)
        e10 = q + e2
        i = -e2 - q
        shift = q - (_pow5bits(i) - _POW5_BITS)
        low, high = power[i, 0], power[i, 1]
        vr = _mul_shift(mv, low, high, shift)
        vp = _mul_shift(mv + _U2, low, high, shift)
        vm = _mul_shift(mv - _U1 - mm_shift, low, high, shift)
        if q <= 1:
            # mv = 4 m2 has at least two trailing zero bits; mm one iff mm_shift is 1.
            vr_trailing_zeros = True
            if accept_bounds:
                vm_trailing_zeros = mm_shift == _U1
            else:
                vp -= _U1  # mp = mv + 2 has at least one trailing zero bit
        elif q < 63:
            # Whether the full product has at least q trailing zeros: p2(mv) >= q.
            vr_trailing_zeros = (mv & ((_U1 << np.uint64(q)) - _U1)) == _U0
    # Step 4: drop digits while the interval's ends still differ.
    removed = 0
    last_removed = _U0
    if vm_trailing_zeros or vr_trailing_zeros:  # the general case (rare)
        while vp // _U10 > vm // _U10:
            vm_trailing_zeros = vm_trailing_zeros and vm % _U10 == _U0
            vr_trailing_zeros = vr_trailing_zeros and last_removed == _U0
            last_removed = vr % _U10
            vr //= _U10
            vp //= _U10
            vm //= _U10
            removed += 1
        if vm_trailing_zeros:
            while vm % _U10 == _U0:
                vr_trailing_zeros = vr_trailing_zeros and last_removed == _U0
                last_removed = vr % _U10
                vr //= _U10
                vp //= _U10
                vm //= _U10
                removed += 1
        if vr_trailing_zeros and last_removed == _U5 and vr % _U2 == _U0:
            last_removed = _U4  # the exact value is ...50..0: round to even
        round_up = (vr == vm and (not accept_bounds or not vm_trailing_zeros)) or (
            last_removed >= _U5
        )
    else:  # the common case
        round_up = False
        while vp // _U10 > vm // _U10:
            round_up = vr % _U10 >= _U5
            vr //= _U10
            vp //= _U10
            vm //= _U10
            removed += 1
        round_up = round_up or vr == vm
    digits = vr + (_U1 if round_up else _U0)
    exponent = e10 + removed
    while digits % _U10 == _U0:
        digits //= _U10
        exponent += 1
    return digits, exponent


def _decimal_length(value):
    """The number of decimal digits of ``value`` (1 <= value < 10^17)."""
    length = 1
    bound = np.uint64(10)
    while value >= bound and length < 17:
        bound *= _U10
        length += 1
    return length


def _write_digits(out, end, digits, count):
    """Write the ``count`` decimal digits of ``digits`` into ``out[end - count : end]``."""
    for k in range(end - 1, end - count - 1, -1):
        out[k] = np.uint8(48) + np.uint8(digits % _U10)
        digits //= _U10


def _write_float(bits, out, at, inverse, power):
    """Write ``repr`` of the double whose bits are ``bits`` as ASCII into ``out`` from index
    ``at``; the next free index."""
    negative = (bits & _SIGN) != _U0
    bits &= ~_SIGN
    if np.int64(bits >> _U52) == _EXPONENT_ALL:
        if (bits & _MANTISSA) != _U0:  # "nan", whatever its sign
            out[at], out[at + 1], out[at + 2] = 110, 97, 110
            return at + 3
        if negative:
            out[at] = 45  # "-"
            at += 1
        out[at], out[at + 1], out[at + 2] = 105, 110, 102  # "inf"
        return at + 3
    if negative:
        out[at] = 45
        at += 1
    if bits == _U0:
        out[at], out[at + 1], out[at + 2] = 48, 46, 48  # "0.0"
        return at + 3
    digits, exponent = _shortest_digits(bits, inverse, power)
    count = _decimal_length(digits)
    point = count + exponent  # the value is 0.d1d2... x 10^point
    if point <= -4 or point > 16:  # exponent notation, as repr: 1e+16, 1.5e-07
        if count == 1:
            out[at] = np.uint8(48) + np.uint8(digits)
            at += 1
        else:  # d.ddd: the digits after the point first, then the first one
            _write_digits(out, at + count + 1, digits, count - 1)
            lead = digits
            for _ in range(count - 1):
                lead //= _U10
            out[at] = np.uint8(48) + np.uint8(lead)
            out[at + 1] = 46  # "."
            at += count + 1
        out[at] = 101  # "e"
        power10 = point - 1
        out[at + 1] = 45 if power10 < 0 else 43  # "-" or "+"
        at += 2
        power10 = abs(power10)
        if power10 >= 100:
            out[at] = 48 + power10 // 100
            at += 1
        out[at] = 48 + (power10 // 10) % 10
        out[at + 1] = 48 + power10 % 10
        return at + 2
    if point <= 0:  # 0.000ddd
        out[at], out[at + 1] = 48, 46
        at += 2
        for _ in range(-point):
            out[at] = 48
            at += 1
        _write_digits(out, at + count, digits, count)
        return at + count
    if point >= count:  # ddd000.0
        _write_digits(out, at + count, digits, count)
        at += count
        for _ in range(point - count):
            out[at] = 48
            at += 1
        out[at], out[at + 1] = 46, 48
        return at + 2
    # ddd.ddd: the digits after the point, then those before it
    after = count - point
    _write_digits(out, at + count + 1, digits, after)
    for _ in range(after):
        digits //= _U10
    _write_digits(out, at + point, digits, point)
    out[at + point] = 46
    return at + count + 1


def _format_rows(values, out, inverse, power):
    """CSV rows of the doubles whose bits are ``values`` (N, C) uint64: each row's C
    texts joined by commas, ``\\n`` after each row, as ASCII into ``out`` (at least
    N C (MAX_CHARS + 1) bytes); returns the number of bytes written."""
    at = 0
    rows, count = values.shape
    for row in range(rows):
        for column in range(count):
            at = _write_float(values[row, column], out, at, inverse, power)
            out[at] = 44 if column < count - 1 else 10  # "," or "\n"
            at += 1
    return at


def _compiled_functions() -> dict[str, object]:
    """The numba versions (compiled on first use, cached on disk) and the tables."""
    if _compiled:
        return _compiled
    with _lock:
        if not _compiled:
            import numba

            from ..dynamics.numba_start import ready_numba

            ready_numba()  # numba's target loaded without scipy.linalg
            options = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
            namespace = globals()
            for name in (
                "_pow5bits", "_log10_pow2", "_log10_pow5", "_mul_shift", "_pow5_factor",
                "_shortest_digits", "_decimal_length", "_write_digits", "_write_float",
            ):  # fmt: skip
                namespace[name] = numba.njit(inline="always", **options)(namespace[name])
            inverse, power = tables()
            rows = numba.njit(**options)(_format_rows)
            _compiled.update({"rows": rows, "inverse": inverse, "power": power})
    return _compiled


def format_rows(values: np.ndarray) -> bytes:
    """The CSV rows of ``values`` (shape (N, C), floats): each value as ``repr(value)``,
    a row's values joined by ``,``, each row ending in ``\\n``; ASCII bytes.

    Memory: the rows' text at its longest, N C (MAX_CHARS + 1) bytes, for the call.
    """
    values = np.ascontiguousarray(values, dtype=np.float64)
    if values.ndim != 2:
        raise ValueError(f"values: expected shape (N, C), got {values.shape}")
    functions = _compiled_functions()
    out = np.empty(values.size * (MAX_CHARS + 1), dtype=np.uint8)
    length = functions["rows"](
        values.view(np.uint64), out, functions["inverse"], functions["power"]
    )
    return out[:length].tobytes()


def shortest_repr(value: float) -> str:
    """``repr(float(value))`` by the compiled formatter (one value; for tests)."""
    return format_rows(np.array([[value]], dtype=float))[:-1].decode("ascii")
