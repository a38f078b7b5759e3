"""The compiled float formatter writes the text of ``repr``, bit for bit, and the CSV
writer streams it a block at a time."""

from __future__ import annotations

import io
import math

import numpy as np
from conftest import run
from hypothesis import given, settings
from hypothesis import strategies as st

from upu3.dynamics.columns import ResultColumn
from upu3.io import resultfile, tables
from upu3.io.shortest import MAX_CHARS, format_rows, shortest_repr
from upu3.io.shortest import tables as ryu_tables


def _python_rows(values: np.ndarray) -> str:
    return "".join(",".join(map(float.__repr__, row)) + "\n" for row in values.tolist())


def _hard_cases() -> list[float]:
    """Values where a shortest-digits formatter goes wrong if it goes wrong anywhere."""
    cases = [0.0, -0.0, math.nan, -math.nan, math.inf, -math.inf, 0.1 + 0.2, 1 / 3, 2 / 3]
    cases += [5e-324, -5e-324, 1e-323, 2.2250738585072009e-308, 2.2250738585072014e-308]
    cases += [np.nextafter(2.2250738585072014e-308, 0.0), 1.7976931348623157e308]
    cases += [float(10.0**k) for k in range(-323, 309)]  # every power of ten, rounded
    cases += [float(f"1e{k}") for k in range(-323, 309)]  # and read as decimal text
    cases += [math.ldexp(1.0, k) for k in range(-1074, 1024)]  # powers of two (narrow below)
    cases += [float(k) for k in range(-1000, 1001)]  # integers
    for k in (15, 16, 17, 22, 23):
        for offset in (-2, -1, 0, 1, 2):
            cases.append(float(10**k + offset))
    cases += [float(2**53 + k) for k in range(-4, 5)]
    # Fixed and exponent notation meet at 1e-4 and 1e16.
    cases += [1e-4, np.nextafter(1e-4, 0.0), 9.9999e-5, 1e16, np.nextafter(1e16, 0.0)]
    cases += [9999999999999998.0, 123456789012345680.0, 0.000123, 1.5e-7]
    # Ties: a mantissa divisible by a power of five whose shortest form drops a final 5.
    for r in range(1, 23):
        for t in (1, 3, 7):
            m = 5**r * t
            if m < 2**53:
                for e in range(-60, 80, 7):
                    cases.append(math.ldexp(float(m), e))
    return [float(v) for v in cases]


def test_hard_cases_are_repr():
    values = np.array(_hard_cases())
    text = format_rows(values[:, None]).decode("ascii")
    assert text == _python_rows(values[:, None])
    assert max(len(repr(float(v))) for v in values) <= MAX_CHARS


def test_random_doubles_of_every_exponent_are_repr():
    """Every bit pattern equally likely: every exponent, subnormals, NaNs of any payload."""
    rng = np.random.default_rng(24)
    bits = rng.integers(0, 2**64 - 1, size=(20_000, 4), dtype=np.uint64, endpoint=True)
    values = bits.view(np.float64)
    assert format_rows(values).decode("ascii") == _python_rows(values)
    measured = rng.normal(size=(10_000, 3)) * 10.0 ** rng.integers(-8, 8, size=(10_000, 3))
    assert format_rows(measured).decode("ascii") == _python_rows(measured)


@settings(max_examples=200, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True))
def test_any_float_is_repr(value):
    assert shortest_repr(value) == repr(value)


def test_the_tables_are_the_powers_of_five():
    """Ryu's 125-bit tables, from their definition: 5^i to its top 125 bits, and the
    rounded-up inverse."""
    inverse, power = ryu_tables()
    for i in (0, 1, 27, 55, 325):
        value, five = int(power[i, 1]) << 64 | int(power[i, 0]), 5**i
        assert value.bit_length() == 125
        shift = five.bit_length() - 125
        if shift >= 0:
            assert value << shift <= five < (value + 1) << shift
        else:
            assert value == five << -shift
    for q in (0, 1, 100, 341):
        value, bits = int(inverse[q, 1]) << 64 | int(inverse[q, 0]), (5**q).bit_length()
        assert (value - 1) * 5**q <= 2 ** (bits - 1 + 125) < value * 5**q


def test_csv_rows_compiled_and_python_are_the_same_bytes():
    rng = np.random.default_rng(3)
    columns = [rng.normal(size=tables.COMPILED_FROM) for _ in range(3)]
    columns[1][::7] = 0.0
    expected = _python_rows(np.column_stack(columns))
    assert tables.csv_rows(columns) == expected  # the compiled path
    small = [column[:10] for column in columns]
    assert tables.csv_rows(small) == _python_rows(np.column_stack(small))


class _Recording(io.StringIO):
    """A text stream that remembers the longest single write."""

    longest = 0

    def write(self, text: str) -> int:
        self.longest = max(self.longest, len(text))
        return super().write(text)


def test_the_writer_formats_a_block_of_rows_at_a_time(monkeypatch):
    """A long piece is formatted BLOCK_ROWS rows at a time: no write (and no text held)
    longer than a block's, and the same bytes as the whole at once."""
    monkeypatch.setattr(tables, "BLOCK_ROWS", 2000)
    rng = np.random.default_rng(5)
    values = rng.normal(size=(9000, 4))
    columns = [ResultColumn(name, "N", None, lambda piece, k=k: piece[:, k])
               for k, name in enumerate("abcd")]  # fmt: skip
    stream = _Recording()
    writer = resultfile.ResultWriter(columns, "csv", stream)
    writer.write(values)
    assert writer.close() == 9000
    assert stream.getvalue() == "a,b,c,d\n" + _python_rows(values)
    assert stream.longest <= 2000 * 4 * (MAX_CHARS + 1)
    assert stream.longest < len(stream.getvalue()) / 4


def test_solve_streams_its_csv_a_bounded_piece_at_a_time(capsys, monkeypatch):
    """``upu3 solve`` to CSV computes STREAM_CHUNK samples a piece (its memory is a
    piece's), with the bytes of the run at once."""
    from upu3.app.commands import solve

    pieces = []

    def recorded(*args, **kwargs):
        for piece in solve_motion_chunks(*args, **kwargs):
            pieces.append(len(piece))
            yield piece

    argv = ("solve", "--case", "combined", "--samples", "250", "--columns", "t,f_A,f_B,f_C")
    whole = run(capsys, *argv)[1]
    solve_motion_chunks = solve.solve_motion_chunks
    monkeypatch.setattr(solve, "STREAM_CHUNK", 100)
    monkeypatch.setattr(solve, "solve_motion_chunks", recorded)
    assert run(capsys, *argv)[1] == whole
    assert pieces == [100, 100, 50]
