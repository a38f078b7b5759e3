"""Force tables (the input of ``upu3 simulate``): CSV as the csv module writes it, quoted
or not, streamed from a file or standard input without a size cap, and every malformed
table refused in one line naming its line and column."""

from __future__ import annotations

import csv
import io
import sys
import tracemalloc

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import FUZZ

import upu3
from upu3.io.forcetable import FORCE_COLUMNS, parse_force_table, read_force_table
from upu3.simulation.forces import ForceTable


def test_force_table_written_by_the_csv_module_is_read(tmp_path):
    path = tmp_path / "quoted.csv"
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream, quoting=csv.QUOTE_ALL)
        writer.writerow(["t", "f_A", "f_B", "f_C", "note"])
        writer.writerow([0.0, 1.0, 2.0, 3.0, "a, quoted, cell"])
        writer.writerow([0.5, 4.0, 5.0, 6.0, 'with "quotes"\nand a newline'])
    table = read_force_table(path)
    np.testing.assert_array_equal(table.time, [0.0, 0.5])
    np.testing.assert_array_equal(table.force, [[1, 2, 3], [4, 5, 6]])
    assert table.initial_state is None
    # The default dialect too: a quoted header cell and CRLF line ends.
    table = parse_force_table('"t",f_A,"f_B",f_C\r\n0,1,2,3\r\n1,"4",5,6\r\n')
    np.testing.assert_array_equal(table.force[1], [4, 5, 6])


def test_force_table_errors_still_name_line_and_column():
    with pytest.raises(upu3.MotionError, match=r"line 3, column f_B: 'x' is not a number"):
        parse_force_table('t,f_A,f_B,f_C\n0,1,2,3\n1,4,"x",6\n')
    with pytest.raises(upu3.MotionError, match=r"line 3, column t: 0.0 s does not increase"):
        parse_force_table("t,f_A,f_B,f_C\n0,1,2,3\n0,4,5,6\n")
    with pytest.raises(upu3.MotionError, match=r"line 2: not CSV \(field larger than"):
        parse_force_table('t,f_A,f_B,f_C,x\n0,1,2,3,"' + "9" * 200_000 + '"\n1,1,1,1,1\n')


class _LongRows(io.RawIOBase):
    """A CSV stream made on the fly: rows of 100 kB, most of it an ignored column."""

    def __init__(self, rows: int, pad: int) -> None:
        self._chunks = self._make(rows, pad)
        self._chunk = memoryview(b"")
        self._at = 0
        self.size = 0

    @staticmethod
    def _make(rows: int, pad: int):
        yield b"t,f_A,f_B,f_C,pad\n"
        filler = b"x" * pad
        for k in range(rows):
            yield b"%d,1,2,3,%s\n" % (k, filler)

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        while self._at >= len(self._chunk):
            chunk = next(self._chunks, None)
            if chunk is None:
                return 0
            self._chunk, self._at = memoryview(chunk), 0
        count = min(len(buffer), len(self._chunk) - self._at)
        buffer[:count] = self._chunk[self._at : self._at + count]
        self._at += count
        self.size += count
        return count


@pytest.mark.slow
def test_force_tables_are_streamed_without_a_size_cap(monkeypatch):
    """210 MB (beyond the former 200 MB cap) read with a few MB of memory."""
    raw = _LongRows(2100, 100_000)
    monkeypatch.setattr(
        sys, "stdin", io.TextIOWrapper(io.BufferedReader(raw, 1 << 20), encoding="utf-8")
    )
    tracemalloc.start()
    try:
        table = read_force_table("-")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert raw.size > 200_000_000
    assert table.time.shape == (2100,) and table.time[-1] == 2099.0
    assert peak < 20_000_000, peak


def test_a_json_file_given_as_forces_is_called_json(tmp_path):
    path = tmp_path / "forces.json"
    path.write_text('{"columns": {"t": [0, 1], "f_A": [1, 2]}}\n')
    from upu3.io.forcetable import read_force_table

    with pytest.raises(upu3.MotionError, match=r"looks like JSON .*expected CSV with a header"):
        read_force_table(path)


# --- fuzzing: any text gives a force table or one clean line ------------------------------


@pytest.mark.slow  # fuzzing: 300 examples
@FUZZ
@given(st.text(max_size=300))
def test_any_text_gives_a_force_table_or_a_motion_error(text):
    try:
        table = parse_force_table(text)
    except upu3.MotionError as error:
        assert "\n" not in str(error)
    else:
        assert isinstance(table, ForceTable)


cells = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["", " ", "1e999", "-0", "0x1", "1,5", "abc", "1e-400", "+3"]),
)


@pytest.mark.slow  # fuzzing: 300 examples
@FUZZ
@given(
    st.permutations([*FORCE_COLUMNS, "extra"]).map(lambda names: names[: 3 + len(names) % 3]),
    st.lists(st.lists(cells, min_size=3, max_size=6), max_size=6),
)
def test_csv_like_tables_give_a_force_table_or_a_motion_error(header, rows):
    text = "\n".join([",".join(header), *(",".join(row) for row in rows)])
    try:
        table = parse_force_table(text)
    except upu3.MotionError as error:
        assert "\n" not in str(error)
    else:
        assert np.all(np.diff(table.time) > 0) and np.all(np.isfinite(table.force))


def test_a_good_table_is_read(tmp_path):
    path = tmp_path / "forces.csv"
    path.write_text("t,f_A,f_B,f_C,P_A\n0,1,2,3,9\n0.5,4,5,6,9\n")
    table = read_force_table(path)
    np.testing.assert_array_equal(table.time, [0.0, 0.5])
    np.testing.assert_array_equal(table.force, [[1, 2, 3], [4, 5, 6]])
