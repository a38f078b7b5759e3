"""Design sweeps: the ``[sweep]`` specification and the designs it names.

A sweep varies keys of the manipulator file (``geometry.base_radius``, ``mass.platform``:
the ``section.key`` layout of :mod:`upu3.model.config`) over a base model, along one
trajectory. ``[sweep.grid]`` gives lists (their full product), ``[sweep.random]`` gives
``count`` uniform draws in ``[min, max]`` ranges; with both, every grid point meets every
draw. Design ``d`` is grid point ``d // count`` and draw ``d % count``, and its parameters
depend on the specification alone (never on how the designs are later split up).

This module reads and checks the specification; :mod:`upu3.analysis.sweep_designs` lists
the designs and the computation per design is :mod:`upu3.analysis.sweep_eval`. It imports
no Dask, pandas or Arrow.
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import json
import math
import os
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError, show
from ..model.config import parse_mapping
from ..model.declaration import SECTIONS, key_text, suggest_key
from ..model.manipulator import Manipulator
from ..motion.base import Motion, uniform_times
from ..motion.cosine import PAPER_CASES, CosineMotion
from ..motion.table import TableMotion
from ..motion.trajectory import trajectory_from_mapping
from ..userfiles import read_text

DEFAULT_SAMPLES = 241
SWEEP_KEYS = ("model", "trajectory", "samples", "grid", "random")
# The kinds of model keys that a uniform draw can give (numbers).
NUMERIC_KINDS = ("length", "mass", "angle", "com", "gravity")

# The metrics of a design, in the order of the columns, with their SI units.
METRICS: dict[str, str] = {
    "reachable": "",
    "error": "",
    "peak_force": "N",
    "peak_force_A": "N",
    "peak_force_B": "N",
    "peak_force_C": "N",
    "rms_force": "N",
    "peak_power": "W",
    "stroke_min": "m",
    "stroke_max": "m",
    "worst_condition": "1",
    "peak_holding_moment": "N m",
    "limit_samples": "1",
}
# The structural metrics (the extremes over the motion, upu3 size's), each a column of a
# sweep whose base model gives its section: (unit, section).
STRUCTURE_METRICS: dict[str, tuple[str, str]] = {
    "min_stiffness": ("N/m", "stiffness"),
    "lowest_frequency": ("Hz", "stiffness"),
    "min_clearance": ("m", "collision"),
    "min_buckling_margin": ("1", "structure"),
}


@dataclass(frozen=True)
class SweepSpec:
    """A checked ``[sweep]`` specification.

    Attributes
    ----------
    source : str
        Where it came from (the file's path), for messages.
    model_data : dict
        The base model as a TOML mapping (the paper's: empty).
    model_source : str
        The base model's file, or ``"paper"``.
    trajectory : dict
        The ``[trajectory]`` table (:func:`~upu3.motion.trajectory.trajectory_from_mapping`):
        ``{"kind": "cosine", "amplitude": (x*, y*, z*) m, "duration": s}`` is eq. (4) from
        each design's central configuration (a paper case is one of these; with
        ``"start"`` it is absolute); ``waypoints`` and ``helix`` as written, a ``table``
        as the SHA-256 of its rows (``"rows"``). Every kind but eq. (4) without a start
        gives absolute positions of G (frame 0), the same for every design.
    samples : int or None
        Uniform samples per design, both ends of the motion included; None: a table's
        own rows (when the specification gives no ``samples``).
    grid : dict
        ``section.key`` -> the list of its values.
    random : dict
        ``section.key`` -> ``(min, max)``.
    count, seed : int
        Uniform draws and the seed of their generator (``count`` is 1 without ranges).
    template : Motion
        The trajectory's motion for the base model (the motion itself of an absolute
        trajectory; a table's file is read once, relative to the specification's folder).
    """

    source: str
    model_data: dict[str, Any]
    model_source: str
    trajectory: dict[str, Any]
    samples: int
    grid: dict[str, list[Any]] = field(default_factory=dict)
    random: dict[str, tuple[float, float]] = field(default_factory=dict)
    count: int = 1
    seed: int = 0
    template: Motion | None = field(default=None, compare=False, repr=False)

    @property
    def relative(self) -> bool:
        """Whether the motion starts at each design's central configuration (eq. (4)
        without ``start``); every other trajectory is absolute, the same for every design."""
        return self.trajectory["kind"] == "cosine" and "start" not in self.trajectory

    @property
    def keys(self) -> list[str]:
        """The swept keys: the grid's, then the ranges', in the order given."""
        return [*self.grid, *self.random]

    @property
    def size(self) -> int:
        """The number of designs."""
        return math.prod(len(values) for values in self.grid.values()) * self.count

    def fingerprint(self) -> str:
        """Canonical JSON of everything that decides the designs and their rows (not the
        file's path): ``--resume`` reuses rows only of the same fingerprint."""
        return json.dumps(
            {
                "model": self.model_data,
                "trajectory": self.trajectory,
                "samples": self.samples,
                "grid": self.grid,
                "random": {k: list(v) for k, v in self.random.items()},
                "count": self.count,
                "seed": self.seed,
            },
            sort_keys=True,
            default=list,
        )

    @property
    def metrics(self) -> dict[str, str]:
        """The columns of its rows beyond the swept keys, with their units:
        :data:`METRICS`, then the :data:`STRUCTURE_METRICS` of the sections the base model
        gives or a swept key is in (``[stiffness]``, ``[collision]``, ``[structure]``)."""
        given = set(self.model_data) | {key.split(".")[0] for key in self.keys}
        extra = {name: unit for name, (unit, section) in STRUCTURE_METRICS.items()
                 if section in given}  # fmt: skip
        return METRICS | extra

    def base_manipulator(self) -> Manipulator:
        """The base model, no key swept."""
        return Manipulator.from_mapping(self.model_data, self.model_source)

    def motion(self, manipulator: Manipulator) -> Motion:
        """The trajectory of a design: eq. (4) from its central configuration, waypoints
        checked against it (:class:`~upu3.errors.MotionError` naming the waypoint and the
        leg), any other the same for every design."""
        if self.relative or self.trajectory["kind"] == "waypoints":
            return trajectory_from_mapping(self.trajectory, manipulator, self.source)
        return self.template if self.template is not None else self._template()

    def _template(self) -> Motion:
        return trajectory_from_mapping(self.trajectory, self.base_manipulator(), self.source)

    def times(self) -> np.ndarray:
        """The sample times of every design, s; shape (samples,): ``samples`` uniform
        ones, or a table's own rows when ``samples`` is None."""
        motion = self.template if self.template is not None else self._template()
        if self.samples is None:
            return np.array(motion.default_times())
        return uniform_times(motion.duration, self.samples)

    def design_data(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """The model file of a design: the base model with the swept ``values``."""
        data = copy.deepcopy(self.model_data)
        for key, value in values.items():
            section, name = key.split(".")
            data.setdefault(section, {})[name] = value
        return data


def read_sweep_spec(path: str | os.PathLike[str]) -> SweepSpec:
    """Read and check a sweep specification file (TOML with a ``[sweep]`` table).

    ``model`` is read relative to the specification's folder. Raises
    :class:`~upu3.errors.ConfigError` naming the entry at fault.
    """
    data, source = _read_toml(path, "sweep specification")
    return parse_sweep_spec(data, source, Path(path).parent)


def _read_toml(path: str | os.PathLike[str], option: str) -> tuple[dict[str, Any], str]:
    """The TOML document of ``path``; errors name ``option`` and the path."""
    text = read_text(path, option, "TOML", ConfigError, max_bytes=10_000_000)
    try:
        return tomllib.loads(text), str(Path(path))
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: invalid TOML: {error}") from None


def _suggest(name: str, known: list[str] | tuple[str, ...]) -> str:
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.5)
    return f"; did you mean '{close[0]}'?" if close else f"; known keys: {', '.join(known)}"


def _integer(where: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"{where} = {show(value)}: must be an integer >= {minimum}")
    return value


def _kind(source: str, key: str) -> str:
    """The kind of a swept ``section.key`` (:data:`~upu3.model.declaration.SECTIONS`), with
    the model files' suggestions for an unknown one (written as ``section.key``)."""
    section, dot, name = key.partition(".")
    if section in SECTIONS and name in SECTIONS[section]:
        return SECTIONS[section][name].kind
    if dot and section not in SECTIONS:
        parse_mapping({section: {}}, source)  # raises: unknown section, with its hint
    hint = suggest_key(section if dot else None, name if dot else key)
    bare = re.fullmatch(r"; did you mean '([^'.]+)'\?", hint)
    if bare and dot:  # a key of the same section: named with it
        hint = f"; did you mean '{section}.{bare.group(1)}'?"
    raise ConfigError(f"{source}: unknown key {key_text(key)!r}{hint}")


def _check_value(source: str, key: str, value: Any) -> Any:
    """``value`` for ``key``, checked as a model file checks it (its errors otherwise)."""
    section, name = key.split(".")
    parsed = parse_mapping({section: {name: value}}, source)
    attribute, kind = SECTIONS[section][name].attribute, SECTIONS[section][name].kind
    return parsed[attribute] if kind in NUMERIC_KINDS else value  # numbers as floats


def _trajectory(
    source: str, value: Any, base: Manipulator, folder: str | os.PathLike[str]
) -> tuple[dict[str, Any], Motion]:
    """The trajectory of a sweep as its ``[trajectory]`` table, and its motion for the
    base model (:func:`~upu3.motion.trajectory.trajectory_from_mapping`, waypoints not
    checked: their reach is each design's)."""
    if isinstance(value, str):
        if value not in PAPER_CASES:
            raise ConfigError(
                f"{source}: sweep.trajectory = {show(value)}: must be one of "
                f"{', '.join(PAPER_CASES)} or a [trajectory] table"
            )
        value = {"kind": "cosine", "case": value}
    if not isinstance(value, Mapping):
        raise ConfigError(
            f"{source}: trajectory = {show(value)}: expected a paper case name or a table"
        )
    table = {"kind": "cosine", **value}  # eq. (4) when no kind is given
    if table["kind"] == "cosine" and "case" not in table and "amplitude" not in table:
        table["case"] = "vertical"
    motion = trajectory_from_mapping(table, base, source, folder, check_reach=False)
    if isinstance(motion, CosineMotion):
        table = {"kind": "cosine", "amplitude": list(motion.amplitude)}
        table["duration"] = motion.duration
        if "start" in value:  # absolute; else from each design's central configuration
            table["start"] = list(motion.start)
    elif isinstance(motion, TableMotion):  # the rows themselves (a file is read once)
        table = {"kind": "table", "rows": _digest(motion)}
    else:
        table = motion.to_dict()
    return table, motion


def _digest(motion: TableMotion) -> str:
    """The SHA-256 of a table's arrays: the fingerprint of its rows."""
    arrays = [motion.time, motion.position]
    if motion.velocity is not None:
        arrays += [motion.velocity, motion.acceleration]
    return hashlib.sha256(b"".join(np.ascontiguousarray(a).tobytes() for a in arrays)).hexdigest()


def parse_sweep_spec(
    data: Mapping[str, Any], source: str = "sweep", folder: str | os.PathLike[str] = "."
) -> SweepSpec:
    """A :class:`SweepSpec` from a parsed TOML document (``folder``: where a relative
    ``model`` file is)."""
    if not isinstance(data, Mapping) or not isinstance(data.get("sweep"), Mapping):
        raise ConfigError(f"{source}: expected a [sweep] table")
    for key in data:
        if key not in ("sweep", "trajectory"):
            raise ConfigError(
                f"{source}: unknown section [{key}]" + _suggest(str(key), ("sweep", "trajectory"))
            )
    sweep = data["sweep"]
    for key in sweep:
        if key not in SWEEP_KEYS:
            raise ConfigError(f"{source}: unknown key 'sweep.{key}'" + _suggest(key, SWEEP_KEYS))
    model_data: dict[str, Any] = {}
    model_source = "paper"
    if "model" in sweep:
        model = sweep["model"]
        if not isinstance(model, str) or not model:
            raise ConfigError(f"{source}: sweep.model = {show(model)}: expected a file name")
        model_data, model_source = _read_toml(Path(folder) / model, f"{source}: sweep.model")
    if "trajectory" in sweep and "trajectory" in data:
        raise ConfigError(f"{source}: give sweep.trajectory or [trajectory], not both")
    base = Manipulator.from_mapping(model_data, model_source)  # valid on its own
    trajectory, motion = _trajectory(
        source, sweep.get("trajectory", data.get("trajectory", "vertical")), base, folder
    )
    samples = None  # a table's own rows, as upu3 solve samples it
    if "samples" in sweep or not isinstance(motion, TableMotion):
        samples = _integer(f"{source}: sweep.samples", sweep.get("samples", DEFAULT_SAMPLES), 2)

    grid: dict[str, list[Any]] = {}
    table = sweep.get("grid", {})
    if not isinstance(table, Mapping):
        raise ConfigError(f"{source}: sweep.grid = {show(table)}: expected a table")
    for key, values in table.items():
        where = f"{source}: sweep.grid.{key}"
        _kind(f"{source}: sweep.grid", key)
        if not isinstance(values, list):
            raise ConfigError(f"{where} = {show(values)}: expected a list of values")
        if not values:
            raise ConfigError(f"{where} = []: empty list, give at least one value")
        grid[key] = [_check_value(where, key, value) for value in values]

    random: dict[str, tuple[float, float]] = {}
    table = sweep.get("random", {})
    if not isinstance(table, Mapping):
        raise ConfigError(f"{source}: sweep.random = {show(table)}: expected a table")
    count, seed = 1, 0
    for key, value in table.items():
        where = f"{source}: sweep.random.{key}"
        if key == "count":
            count = _integer(where, value, 1)
            continue
        if key == "seed":
            seed = _integer(where, value, 0)
            continue
        kind = _kind(f"{source}: sweep.random", key)
        if kind not in NUMERIC_KINDS:
            raise ConfigError(f"{where}: {key} is not a number, it can only be a grid list")
        if key in grid:
            raise ConfigError(f"{where}: {key} is in [sweep.grid] too; give it once")
        if not isinstance(value, list) or len(value) != 2:
            if isinstance(value, list) and not value:
                raise ConfigError(f"{where} = []: empty range, expected [min, max]")
            raise ConfigError(f"{where} = {show(value)}: expected a range [min, max]")
        low, high = (_check_value(where, key, v) for v in value)
        low, high = float(low), float(high)
        if low > high:
            raise ConfigError(f"{where} = {show(value)}: min {show(low)} > max {show(high)}")
        random[key] = (low, high)
    if ("count" in table or "seed" in table) and not random:
        raise ConfigError(f"{source}: [sweep.random] has count but no range [min, max]")
    if random and "count" not in table:
        raise ConfigError(f"{source}: [sweep.random] needs count, the number of draws")
    if not grid and not random:
        raise ConfigError(f"{source}: no designs: give [sweep.grid] lists or [sweep.random] ranges")
    return SweepSpec(
        source, model_data, model_source, trajectory, samples, grid, random, count, seed,
        motion,
    )  # fmt: skip
