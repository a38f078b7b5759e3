"""A motion from a ``[trajectory]`` table (TOML) or a CSV table: the four kinds.

``kind = "cosine"`` is eq. (4) (:class:`~upu3.motion.cosine.CosineMotion`),
``"waypoints"`` :class:`~upu3.motion.waypoints.WaypointMotion`, ``"helix"``
:class:`~upu3.motion.helix.HelixMotion` and ``"table"``
:class:`~upu3.motion.table.TableMotion`. Every motion's ``to_dict()`` gives back its table.
"""

from __future__ import annotations

import difflib
import os
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import MotionError, show
from ..model import paper
from ..model.config import parse_mapping
from ..model.manipulator import Manipulator
from ..userfiles import read_text
from .base import Motion, point, positive_duration
from .cosine import PAPER_CASES, CosineMotion
from .helix import HelixMotion
from .table import DERIVATIVE_COLUMNS, POSITION_COLUMNS, TableMotion, parse_table, read_table
from .waypoints import WaypointMotion

# kind -> (required keys, optional keys)
KINDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "cosine": ((), ("case", "amplitude", "start", "duration")),
    "waypoints": (("points", "durations"), ()),
    "helix": (("center", "radius", "turns", "duration"), ("rise",)),
    "table": ((), ("file", *POSITION_COLUMNS, *DERIVATIVE_COLUMNS)),
}


def _nearest(word: str, known: list[str]) -> str:
    close = difflib.get_close_matches(word, known, n=1, cutoff=0.5)
    return f"; did you mean '{close[0]}'?" if close else f"; known: {', '.join(known)}"


def _key_text(key: Any) -> str:
    """A key for a one-line message: as written when plain, else quoted (repr)."""
    text = str(key)
    return text if text.isprintable() and len(text) <= 30 else show(text, 30)


def trajectory_from_mapping(
    table: Mapping[str, Any],
    manipulator: Manipulator | None = None,
    source: str = "trajectory",
    folder: str | os.PathLike[str] | None = None,
    check_reach: bool = True,
) -> Motion:
    """The motion a ``[trajectory]`` table describes.

    Parameters
    ----------
    table : mapping
        ``kind`` and the kind's keys: ``cosine`` (``case`` or ``amplitude = [x*, y*, z*]``
        m, optional ``start`` m (default the central configuration) and ``duration`` s
        (default 3)); ``waypoints`` (``points = [[x, y, z], ...]`` m, ``durations`` s, one
        per segment); ``helix`` (``center`` m, ``radius`` m, ``turns``, ``rise`` m
        (default 0), ``duration`` s); ``table`` (``file``, a CSV path relative to
        ``folder``, or the columns ``t, x, y, z`` and optionally ``vx ... az`` as lists).
    manipulator : Manipulator, optional
        Gives the cosine motion's start and checks every waypoint (default the paper's).
    source : str
        The file the table comes from, for messages.
    folder : path, optional
        Folder a table's ``file`` is relative to (default the current folder).
    check_reach : bool
        Check every waypoint against ``manipulator`` (default); False leaves reach to
        the caller (a sweep checks it design by design).

    Raises
    ------
    MotionError
        One line naming the entry: ``FILE: trajectory.durations[1] = 0: must be a finite
        number > 0 s``, an unknown key or kind with the nearest one, a waypoint out of
        reach naming the leg.
    """
    if not isinstance(table, Mapping):
        raise MotionError(f"{source}: [trajectory] must be a table, got {show(table, 40)}")
    manipulator = manipulator or Manipulator.paper()
    kind = table.get("kind")
    if kind is None:
        raise MotionError(f"{source}: trajectory.kind: missing; one of {', '.join(KINDS)}")
    if not isinstance(kind, str) or kind not in KINDS:
        raise MotionError(
            f"{source}: trajectory.kind = {show(kind, 30)}: unknown"
            + _nearest(str(kind), list(KINDS))
        )
    required, optional = KINDS[kind]
    known = [*required, *optional]
    for key in table:
        if key == "kind" or key in known:
            continue
        owners = [other for other, keys in KINDS.items() if key in keys[0] + keys[1]]
        hint = (
            f"; {key} is a key of kind = {show(owners[0])}, the keys of {show(kind)} are "
            f"{', '.join(known)}"
            if owners
            else _nearest(str(key), known)
        )
        raise MotionError(
            f"{source}: unknown key 'trajectory.{_key_text(key)}' for kind = {show(kind)}" + hint
        )
    missing = [key for key in required if key not in table]
    if missing:
        raise MotionError(
            f"{source}: trajectory.{missing[0]}: missing (kind = {show(kind)} needs "
            f"{', '.join(required)})"
        )
    if kind == "table":
        return _table(table, source, folder)
    try:
        if kind == "cosine":
            return _cosine(table, manipulator)
        if kind == "waypoints":
            checked = manipulator if check_reach else None
            return WaypointMotion(table["points"], table["durations"], checked)
        return HelixMotion(
            center=table["center"],
            radius=table["radius"],
            turns=table["turns"],
            rise=table.get("rise", 0.0),
            duration=table["duration"],
        )
    except MotionError as error:
        raise MotionError(f"{source}: trajectory.{error}") from None


def _cosine(table: Mapping[str, Any], manipulator: Manipulator) -> CosineMotion:
    if ("case" in table) == ("amplitude" in table):
        raise MotionError(
            'case, amplitude: give one of them (case = "vertical", "horizontal" or '
            '"combined", or amplitude = [x*, y*, z*] in m)'
        )
    if "case" in table:
        case = table["case"]
        if not isinstance(case, str) or case not in PAPER_CASES:
            raise MotionError(
                f"case = {show(case, 30)}: unknown" + _nearest(str(case), list(PAPER_CASES))
            )
        amplitude = PAPER_CASES[case]
    else:
        amplitude = point("amplitude", table["amplitude"])
    start = (
        point("start", table["start"])
        if "start" in table
        else tuple(float(v) for v in manipulator.central_position)
    )
    duration = positive_duration("duration", table.get("duration", paper.DURATION))
    return CosineMotion(start=start, amplitude=amplitude, duration=duration)


def _table(
    table: Mapping[str, Any], source: str, folder: str | os.PathLike[str] | None
) -> TableMotion:
    columns = [key for key in table if key not in ("kind", "file")]
    if ("file" in table) == bool(columns):
        raise MotionError(
            f'{source}: trajectory.file: give a CSV file (file = "motion.csv") or the columns '
            f"{', '.join(POSITION_COLUMNS)} as lists, one of them"
        )
    if "file" in table:
        name = table["file"]
        if not isinstance(name, str) or not name.strip() or "\0" in name:
            raise MotionError(
                f"{source}: trajectory.file = {show(name, 40)}: expected the name of a CSV file"
            )
        path = Path(name) if folder is None else Path(folder) / name
        return read_table(path, f"{source}: trajectory.file")
    missing = [key for key in POSITION_COLUMNS if key not in table]
    if missing:
        raise MotionError(
            f"{source}: trajectory.{missing[0]}: missing (a table gives the columns t, x, y, z)"
        )
    if not isinstance(table["t"], list):
        raise MotionError(
            f"{source}: trajectory.t = {show(table['t'], 40)}: expected a list of times in s"
        )
    for key in columns:
        value = table[key]
        if not isinstance(value, list) or len(value) != len(table["t"]):
            raise MotionError(
                f"{source}: trajectory.{key} = {show(value, 40)}: expected a list of "
                f"{len(table['t'])} numbers, one per t"
            )
    derivatives = [key for key in DERIVATIVE_COLUMNS if key in table]

    def stacked(names: tuple[str, ...]):
        return list(zip(*(table[name] for name in names), strict=True))

    try:
        return TableMotion(
            table["t"],
            stacked(POSITION_COLUMNS[1:]),
            stacked(DERIVATIVE_COLUMNS[:3]) if derivatives else None,
            stacked(DERIVATIVE_COLUMNS[3:]) if derivatives else None,
        )
    except MotionError as error:
        raise MotionError(f"{source}: {error}") from None
    except (TypeError, ValueError, OverflowError) as error:
        raise MotionError(
            f"{source}: trajectory.t, x, y, z: expected lists of numbers ({error})"
        ) from None


def read_trajectory_file(
    path: str | os.PathLike[str],
    manipulator: Manipulator | None = None,
    option: str = "--trajectory",
) -> tuple[Motion, list[str]]:
    """The motion of a trajectory file (see :func:`load_trajectory`) and the model's
    sections the file also holds (``["geometry", ...]``; none for a CSV)."""
    source = os.fspath(path)
    if source.lower().endswith(".csv"):
        return read_table(path, option), []
    text = read_text(path, option, "TOML", MotionError, max_bytes=50_000_000)
    if not source.lower().endswith(".toml") and _looks_like_csv(text):
        return parse_table(text, source), []  # a stream (<(...)), a name of another kind
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise MotionError(f"{source}: invalid TOML: {error}") from None
    if "trajectory" not in data:
        raise MotionError(
            f"{source}: no [trajectory] table (a CSV table has a header t,x,y,z, or a name "
            "ending in .csv)"
        )
    model = {key: value for key, value in data.items() if key != "trajectory"}
    parse_mapping(model, source)  # the model's sections beside it are checked, not used
    folder = Path(source).parent
    motion = trajectory_from_mapping(data["trajectory"], manipulator, source, folder)
    return motion, list(model)


def _looks_like_csv(text: str) -> bool:
    """True when the first non-blank line of ``text`` is a CSV header starting with ``t``
    (a TOML file's first line is a comment, a ``[section]`` or a ``key = value``)."""
    for line in text.splitlines():
        if line.strip():
            first = line.split(",", 1)
            return len(first) == 2 and first[0].strip().strip('"') == "t"
    return False


def load_trajectory(path: str | os.PathLike[str], manipulator: Manipulator | None = None) -> Motion:
    """The motion a file describes: a TOML file with a ``[trajectory]`` table (alone or
    beside the model's sections, which are checked and otherwise ignored here:
    :meth:`~upu3.Manipulator.from_toml` reads them), or a CSV table (a name ending in
    ``.csv``, or any name but ``*.toml`` whose first line is a header ``t,...``:
    ``t,x,y,z`` and optionally ``vx,vy,vz,ax,ay,az``, a table motion).

    Parameters
    ----------
    path : path
        The file.
    manipulator : Manipulator, optional
        Gives the cosine motion's start and checks the waypoints (default the paper's).

    Raises
    ------
    MotionError
        One line naming the file and the entry at fault.
    """
    return read_trajectory_file(path, manipulator)[0]
