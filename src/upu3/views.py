"""How a result shows itself and becomes a table: a short text and HTML view, selections of
its samples, plain arrays and pandas DataFrames.

Every result of upu3 (arrays of N samples) prints as a few lines whatever N (at most
:data:`MAX_REPR` characters), and Jupyter shows the same as a small HTML table. pandas is
imported only by :func:`data_frame`, when a result is asked for one.
"""

from __future__ import annotations

import dataclasses
import html
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

MAX_REPR = 1000  # characters of a result's repr, whatever its number of samples


def number(value: Any) -> str:
    """A number for a view: six significant digits, ``-`` for None."""
    if value is None:
        return "-"
    if isinstance(value, bool | np.bool_):
        return str(bool(value))
    if isinstance(value, int | np.integer):
        return str(int(value))
    return f"{float(value):.6g}"


def span(times: np.ndarray | None) -> str:
    """``"t 0 .. 3 s"`` of an array of times (None: no times)."""
    if times is None or len(times) == 0:
        return "no times"
    return f"t {number(times[0])} .. {number(times[-1])} s"


def peak(values: np.ndarray, axis: int = 0) -> np.ndarray:
    """Largest magnitude along ``axis`` (NaN when there are no samples)."""
    values = np.asarray(values, dtype=float)
    if values.shape[axis] == 0:
        return np.full(np.delete(values.shape, axis), np.nan)
    return np.max(np.abs(values), axis=axis)


@dataclass(frozen=True)
class View:
    """What a result shows: a title, facts (label, text) and an optional small table.

    Attributes
    ----------
    title : str
        What the result is, with its size (``"InverseDynamicsResult: 301 samples"``).
    facts : sequence of (str, str)
        Labelled facts, one a line.
    header : sequence of str
        The table's column titles (first: the rows' label column), or empty.
    rows : sequence of sequence of str
        The table's rows, each as long as ``header``.
    """

    title: str
    facts: Sequence[tuple[str, str]] = ()
    header: Sequence[str] = ()
    rows: Sequence[Sequence[str]] = ()

    def text(self) -> str:
        """A few lines of plain text, at most :data:`MAX_REPR` characters."""
        lines = [self.title]
        lines += [f"  {label}: {value}" for label, value in self.facts]
        if self.header:
            cells = [list(self.header), *map(list, self.rows)]
            widths = [max(len(row[k]) for row in cells) for k in range(len(self.header))]
            for row in cells:
                lines.append("  " + "  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)))
        text = "\n".join(lines)
        return text if len(text) <= MAX_REPR else text[: MAX_REPR - 4] + " ..."

    def html(self) -> str:
        """The same as a small HTML table, for Jupyter."""
        out = [f"<div><strong>{html.escape(self.title)}</strong>"]
        if self.facts:
            out.append("<ul>")
            out += [
                f"<li>{html.escape(label)}: {html.escape(value)}</li>"
                for label, value in self.facts
            ]
            out.append("</ul>")
        if self.header:
            out.append("<table><tr>")
            out += [f"<th>{html.escape(cell)}</th>" for cell in self.header]
            out.append("</tr>")
            for row in self.rows:
                out.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>")
            out.append("</table>")
        out.append("</div>")
        return "".join(out)


def leg_table(
    quantities: Sequence[tuple[str, np.ndarray]], legs: Sequence[str] = ("A", "B", "C")
) -> tuple[tuple[str, ...], list[tuple[str, ...]]]:
    """The header and rows of a table of per-leg quantities: one row per quantity
    (``label`` with its unit, three values), one column per leg."""
    header = ("", *legs)
    rows = [(label, *(number(v) for v in values)) for label, values in quantities]
    return header, rows


def field_view(item: Any, title: str | None = None) -> View:
    """A generic view of a dataclass: each field as a fact, an array by its shape and its
    largest magnitude, never by its values."""
    facts = [(field.name, brief(getattr(item, field.name))) for field in dataclasses.fields(item)]
    if title is None:
        title = type(item).__name__
        if hasattr(item, "__len__"):
            title += f": {len(item)} samples"
    return View(title, facts)


def brief(value: Any) -> str:
    """A value in a few characters: an array by shape and largest magnitude."""
    if isinstance(value, np.ndarray):
        shape = "x".join(map(str, value.shape)) or "scalar"
        if value.size and value.dtype.kind in "fiu":
            finite = np.abs(value[np.isfinite(value)])
            top = number(finite.max()) if finite.size else "nan"
            return f"array {shape}, max |value| {top}"
        if value.size and value.dtype.kind == "b":
            return f"array {shape}, {int(np.count_nonzero(value))} true"
        return f"array {shape}"
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return type(value).__name__
    if isinstance(value, tuple) and value and all(isinstance(v, np.ndarray) for v in value):
        return f"{len(value)} arrays"
    if isinstance(value, float | int | np.number) and not isinstance(value, bool):
        return number(value)
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


class Viewed:
    """Mixin: ``repr``, ``_repr_html_`` (Jupyter) from the class's :meth:`view`.

    A dataclass using it must be declared with ``repr=False`` (else the dataclass writes
    its own ``__repr__`` of every array)."""

    def view(self) -> View:
        """What this result shows (by default each field, arrays by shape)."""
        return field_view(self)

    def __repr__(self) -> str:
        return self.view().text()

    def _repr_html_(self) -> str:
        return self.view().html()


class _Columns(Protocol):
    def to_dict(self) -> Mapping[str, np.ndarray]: ...


class Rows:
    """Mixin: a result with ``to_dict()`` (columns of one length, by name) iterates as
    its rows, one ``dict`` a row (column name -> Python number).

    pandas builds a frame from a list-like of mappings (``DataFrame.__init__`` takes an
    iterable that is not a ``Sequence`` as ``list(data)``, then a list of dicts row by
    row, in the order of the first row's keys), so ``pandas.DataFrame(result)`` is
    ``result.to_frame()``: the same columns, in the same order, and values (without
    ``attrs["units"]``; an empty result gives a frame without columns).
    """

    def __iter__(self: _Columns) -> Iterator[dict[str, Any]]:
        columns = self.to_dict()
        names = list(columns)
        for row in zip(*(np.asarray(values).tolist() for values in columns.values()), strict=True):
            yield dict(zip(names, row, strict=True))


def samples_selected(key: Any, n: int) -> slice | np.ndarray:
    """The index into N samples that ``key`` asks for: a slice, a boolean mask of shape
    (N,), integer indices, or one integer (kept as a run of one sample).

    Raises
    ------
    IndexError
        An integer beyond the samples, or a mask of another length.
    TypeError
        ``key`` is none of these.
    """
    if isinstance(key, slice):
        return key
    if isinstance(key, int | np.integer) and not isinstance(key, bool | np.bool_):
        k = int(key)
        if not -n <= k < n:
            raise IndexError(f"sample {k}: the result has {n} samples (0 .. {n - 1})")
        k %= n
        return slice(k, k + 1)
    array = np.asarray(key)
    if array.dtype == bool:
        if array.shape != (n,):
            raise IndexError(f"boolean mask of shape {array.shape}: the result has ({n},) samples")
        return array
    if array.ndim == 1 and (array.dtype.kind in "iu" or array.size == 0):
        array = array.astype(np.intp)
        bad = (array < -n) | (array >= n)
        if np.any(bad):
            raise IndexError(f"sample {int(array[bad][0])}: the result has {n} samples")
        return array
    raise TypeError(
        f"a result is indexed by a slice, a boolean mask, integers or an integer, not {key!r}"
    )


def select_fields(item: Any, key: slice | np.ndarray, n: int) -> dict[str, Any]:
    """The fields of a dataclass of arrays of ``n`` samples (first axis), each array of
    ``n`` samples selected by ``key``; nested dataclasses likewise, other values kept."""
    fields = {}
    for field in dataclasses.fields(item):
        value = getattr(item, field.name)
        if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == n:
            value = value[key]
        elif dataclasses.is_dataclass(value) and not isinstance(value, type):
            value = type(value)(**select_fields(value, key, n))
        fields[field.name] = value
    return fields


def data_frame(columns: Mapping[str, np.ndarray], units: Mapping[str, str], what: str) -> Any:
    """A pandas DataFrame of ``columns`` (one row a sample), the units in
    ``frame.attrs["units"]``; pandas imported here only."""
    try:
        import pandas as pd
    except ImportError as error:  # pandas is optional
        raise ImportError(
            f"{what}.to_frame() needs pandas: pip install pandas (or the upu3[sweep] extra)"
        ) from error
    frame = pd.DataFrame(dict(columns))
    frame.attrs["units"] = dict(units)
    return frame
