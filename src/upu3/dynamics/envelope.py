"""The actuators' operating envelope: the force-speed points of a motion and the curve a
drive must cover, and a rated force-speed curve to hold them against.

A drive (a motor and gearbox, a hydraulic valve) delivers at each speed a force that does
not grow with the speed; a motion needs, at each speed ``v``, the largest ``|f|`` it asks
for at that speed *or faster*. That staircase, ``E(v) = max{|f_k| : |v32_k| >= v}``, is
the envelope: the points of the motion that no other point exceeds in both ``|v32|`` and
``|f|`` (its Pareto front), from the fastest to the strongest. A rating covers the motion
when its curve lies on or above every point; the RMS force (thermal rating), the peak
power and the stroke with its end margins complete the figure (docs/how-to/sizing.md).
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ConfigError, show

# At run time: typing.get_type_hints resolves them.
from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES
from .result import InverseDynamicsResult
from .sizing import ActuatorSizing


def envelope_points(speed: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The envelope's corners: the points ``(|v32|, |f|)`` of (N,) m/s and N that no
    other point exceeds in both, by increasing speed (and so decreasing force)."""
    v, f = np.abs(speed), np.abs(force)
    order = np.lexsort((-f, -v))  # fastest first, the strongest of equal speeds first
    corners, strongest = [], -math.inf
    for k in order:
        if f[k] > strongest:
            corners.append(k)
            strongest = f[k]
    corners = corners[::-1]
    return v[corners], f[corners]


@dataclass(frozen=True)
class ActuatorEnvelope:
    """One actuator's operating points and envelope.

    Attributes
    ----------
    name : str
        ``"A"``, ``"B"`` or ``"C"``.
    speed, force : ndarray, shape (N,)
        The operating points: slider speed ``v32`` (m/s) and force ``f`` (N), signed.
    envelope_speed, envelope_force : ndarray, shape (K,)
        The envelope's corners, ``|v32|`` m/s increasing and ``|f|`` N decreasing.
    sizing : ActuatorSizing
        Peak and RMS force (N), peak power (W), stroke and its margins (m).
    """

    name: str
    speed: np.ndarray
    force: np.ndarray
    envelope_speed: np.ndarray
    envelope_force: np.ndarray
    sizing: ActuatorSizing

    def at(self, speed: Any) -> np.ndarray:
        """``E(v)``, the largest ``|f|`` (N) of the points at ``|v32| >= v`` for each
        ``v`` of ``speed`` (M,) m/s (0 beyond the fastest point)."""
        v = np.atleast_1d(np.asarray(speed, dtype=float))
        index = np.searchsorted(self.envelope_speed, v, side="left")
        padded = np.append(self.envelope_force, 0.0)
        return padded[index]

    def to_dict(self) -> dict[str, Any]:
        """The JSON object: the envelope's corners, RMS force, peak power and stroke."""
        stroke = {
            key: getattr(self.sizing, key)
            for key in ("stroke_min", "stroke_max", "stroke_margin_low", "stroke_margin_high")
        }
        return {
            "envelope_speed": self.envelope_speed.tolist(),
            "envelope_force": self.envelope_force.tolist(),
            "peak_force": self.sizing.peak_force,
            "rms_force": self.sizing.rms_force,
            "peak_power": self.sizing.peak_power,
            **stroke,
        }


@dataclass(frozen=True)
class OperatingEnvelope:
    """The three actuators' envelopes (``envelope["B"]`` or ``envelope.actuators``)."""

    actuators: tuple[ActuatorEnvelope, ActuatorEnvelope, ActuatorEnvelope]

    def __getitem__(self, name: str) -> ActuatorEnvelope:
        return self.actuators[LEG_NAMES.index(name)]

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """An object keyed A, B, C, SI units."""
        return {item.name: item.to_dict() for item in self.actuators}


def operating_envelope(
    result: InverseDynamicsResult, manipulator: Manipulator | None = None
) -> OperatingEnvelope:
    """The operating points and envelopes of the three actuators along a solved motion.

    Parameters
    ----------
    result : InverseDynamicsResult
        A solve of two samples or more (the RMS force is an integral over time).
    manipulator : Manipulator, optional
        Gives the stroke limits the margins are measured to.

    Returns
    -------
    OperatingEnvelope
    """
    sizing = result.summary(manipulator)
    speed, force = result.slider_velocity, result.force
    items = []
    for j, name in enumerate(LEG_NAMES):
        corner_speed, corner_force = envelope_points(speed[:, j], force[:, j])
        items.append(
            ActuatorEnvelope(
                name,
                speed[:, j].copy(),
                force[:, j].copy(),
                corner_speed,
                corner_force,
                sizing.actuators[j],
            )  # fmt: skip
        )
    return OperatingEnvelope(tuple(items))  # type: ignore[arg-type]


@dataclass(frozen=True)
class RatingCheck:
    """Where one actuator's motion leaves a rating, and by how much.

    Attributes
    ----------
    name : str
        The actuator.
    outside : int
        Operating points above the rated curve (or faster than its last speed).
    worst_excess : float
        Largest ``|f| - rated(|v32|)`` over the points, N (<= 0: within the rating).
    worst_speed, worst_force : float
        That point's ``|v32|`` (m/s) and ``|f|`` (N).
    rms_excess : float
        RMS force minus the rated RMS force, N (<= 0: within).
    """

    name: str
    outside: int
    worst_excess: float
    worst_speed: float
    worst_force: float
    rms_excess: float

    def to_dict(self) -> dict[str, float | int | str]:
        """The JSON object, SI units."""
        return {key: getattr(self, key) for key in self.__dataclass_fields__ if key != "name"}

    def verdict(self, samples: int) -> str:
        """The check in words, of ``samples`` operating points (``upu3 size --actuator``
        and ``upu3 report --actuator`` say it): ``"3 of 61 points outside, worst 4.2 N
        above it at 0.12 m/s (42 N); RMS -3.1 N against the rated RMS force (within)"``."""
        if self.outside == 0 and self.rms_excess <= 0.0:
            where = "within the rating"
        else:
            where = (
                f"{self.outside} of {samples} points outside, worst "
                f"{self.worst_excess:.6g} N above it at {self.worst_speed:.6g} m/s "
                f"({self.worst_force:.6g} N)"
            )
        rms = "above" if self.rms_excess > 0.0 else "within"
        return f"{where}; RMS {self.rms_excess:+.6g} N against the rated RMS force ({rms})"


@dataclass(frozen=True)
class ActuatorRating:
    """A rated force-speed curve: the force ``force[k]`` (N) the drive gives up to the
    speed ``speed[k]`` (m/s), linear between the points, nothing faster than the last;
    and the continuous (RMS) force ``rms_force`` (N) it may deliver."""

    speed: tuple[float, ...]
    force: tuple[float, ...]
    rms_force: float

    def __post_init__(self) -> None:
        speed, force = np.asarray(self.speed, float), np.asarray(self.force, float)
        if speed.ndim != 1 or speed.shape != force.shape or speed.size < 2:
            raise ConfigError(
                f"rating.speed, rating.force: expected two lists of the same length >= 2, got "
                f"{show(list(self.speed), 40)} and {show(list(self.force), 40)}"
            )
        if not (np.all(np.isfinite(speed)) and speed[0] >= 0.0 and np.all(np.diff(speed) > 0)):
            raise ConfigError(
                f"rating.speed = {show(speed.tolist(), 50)}: must be finite, >= 0 m/s, increasing"
            )
        if not np.all(np.isfinite(force) & (force >= 0.0)):
            raise ConfigError(f"rating.force = {show(force.tolist(), 50)}: must be finite, >= 0 N")
        if not (math.isfinite(self.rms_force) and self.rms_force > 0.0):
            raise ConfigError(f"rating.rms_force = {show(self.rms_force)}: must be > 0 N")
        object.__setattr__(self, "speed", tuple(speed.tolist()))
        object.__setattr__(self, "force", tuple(force.tolist()))

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> ActuatorRating:
        """The ``[rating]`` table of a TOML file: ``speed`` (m/s), ``force`` (N),
        ``rms_force`` (N)."""
        try:
            with open(path, "rb") as stream:
                table = tomllib.load(stream).get("rating")
        except OSError as error:
            raise ConfigError(f"{os.fspath(path)}: cannot read: {error.strerror}") from None
        except tomllib.TOMLDecodeError as error:
            raise ConfigError(f"{os.fspath(path)}: not TOML: {error}") from None
        if not isinstance(table, dict):
            raise ConfigError(f"{os.fspath(path)}: no [rating] table (speed, force, rms_force)")
        unknown = set(table) - {"speed", "force", "rms_force"}
        if unknown:
            raise ConfigError(
                f"{os.fspath(path)}: unknown key 'rating.{sorted(unknown)[0]}'; known keys: "
                "speed, force, rms_force"
            )
        missing = [key for key in ("speed", "force", "rms_force") if key not in table]
        if missing:
            raise ConfigError(f"{os.fspath(path)}: rating.{missing[0]}: missing")
        try:
            return cls(tuple(table["speed"]), tuple(table["force"]), float(table["rms_force"]))
        except (TypeError, ValueError) as error:
            if isinstance(error, ConfigError):
                raise ConfigError(f"{os.fspath(path)}: {error}") from None
            raise ConfigError(f"{os.fspath(path)}: [rating]: expected numbers ({error})") from None

    def available(self, speed: np.ndarray) -> np.ndarray:
        """The rated force at ``|speed|`` (N,) m/s, N: 0 beyond the last rated speed."""
        return np.interp(np.abs(speed), self.speed, self.force, right=0.0)

    def check(self, envelope: OperatingEnvelope) -> tuple[RatingCheck, ...]:
        """Each actuator's points against the rating."""
        checks = []
        for item in envelope.actuators:
            excess = np.abs(item.force) - self.available(item.speed)
            beyond = np.abs(item.speed) > self.speed[-1]
            k = int(np.argmax(excess))
            checks.append(
                RatingCheck(
                    name=item.name,
                    outside=int(np.count_nonzero((excess > 0.0) | beyond)),
                    worst_excess=float(excess[k]),
                    worst_speed=float(abs(item.speed[k])),
                    worst_force=float(abs(item.force[k])),
                    rms_excess=item.sizing.rms_force - self.rms_force,
                )
            )
        return tuple(checks)
