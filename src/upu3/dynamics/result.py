"""The result contract of every inverse-dynamics method.

Each method (:data:`~upu3.dynamics.api.METHODS`) fills an :class:`InverseDynamicsResult`,
with the joint reactions in a :class:`JointReactions`, so that every test and output runs
over every method.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

# At run time, so that typing.get_type_hints resolves the annotations (sizing.py names
# this module's result under TYPE_CHECKING only).
from ..model.constants import Model
from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES
from ..views import (
    Rows,
    View,
    Viewed,
    data_frame,
    leg_table,
    peak,
    samples_selected,
    select_fields,
    span,
)
from .sizing import Sizing


@dataclass(frozen=True, repr=False)
class JointReactions(Viewed):
    """Forces and moments in the joints of every leg, frame 0.

    Arrays of shape (N, 3, 3) are ``[sample, leg A/B/C, component x/y/z]``.

    Attributes
    ----------
    base_force, base_moment : ndarray, shape (N, 3, 3)
        Exerted by the base on the leg (through the cross) at A1; N, N m. The
        moment is along the leg's constraint couple (the universal joint
        carries none about its two axes).
    slider_force, slider_moment : ndarray, shape (N, 3, 3)
        Exerted by the cylinder on the piston, moment about A3; N, N m. The
        component of the force along the leg is the actuator force.
    platform_force, platform_moment : ndarray, shape (N, 3, 3)
        Exerted by the platform on the leg at A4; N, N m. The moment is along
        the leg's constraint couple (``platform_moment = couple * c_i``).
    couple : ndarray, shape (N, 3)
        Signed magnitude of ``platform_moment`` along the unit couple direction
        ``c_i = z1 x z2``, N m. Where the couples cannot all be told apart
        (vertical base axes: three horizontal couples for two horizontal
        moment components) the distribution is statically indeterminate and
        the one of least norm is reported.
    holding_moment : ndarray, shape (N, 3)
        Moment about G that must act on the platform, beyond the actuators and
        the legs' joints, to keep its orientation; N m. Zero when the joints
        hold the orientation; along the platform's free axis when it has one (z0
        for vertical base axes, the common axis for parallel tilted ones).
    """

    base_force: np.ndarray
    base_moment: np.ndarray
    slider_force: np.ndarray
    slider_moment: np.ndarray
    platform_force: np.ndarray
    platform_moment: np.ndarray
    couple: np.ndarray
    holding_moment: np.ndarray

    def view(self) -> View:
        """N and the peak magnitude of each leg's joint forces and couple."""
        header, rows = leg_table(
            [
                ("peak |F1| N", peak(np.linalg.norm(self.base_force, axis=-1))),
                ("peak |F32| N", peak(np.linalg.norm(self.slider_force, axis=-1))),
                ("peak |F4| N", peak(np.linalg.norm(self.platform_force, axis=-1))),
                ("peak |C| N m", peak(self.couple)),
            ],
            LEG_NAMES,
        )
        return View(f"JointReactions: {self.couple.shape[0]} samples", (), header, rows)


@dataclass(frozen=True, repr=False)
class InverseDynamicsResult(Rows, Viewed):
    """Joint motion and actuator effort for N samples.

    Attributes
    ----------
    method : str
        The method that computed it.
    time : ndarray, shape (N,) or None
        Times, s, when the samples came from a motion.
    position, velocity, acceleration : ndarray, shape (N, 3)
        Of the platform centre G in frame 0 (z0 down); m, m/s, m/s^2.
    joint_position : ndarray, shape (N, 3, 3)
        ``[sample, leg A/B/C, (phi10, phi21, lambda32)]``; rad, rad, m.
    joint_velocity : ndarray, shape (N, 3, 3)
        ``(omega10, omega21, v32)``; rad/s, rad/s, m/s.
    joint_acceleration : ndarray, shape (N, 3, 3)
        ``(eps10, eps21, gamma32)``; rad/s^2, rad/s^2, m/s^2.
    force : ndarray, shape (N, 3)
        ``f_i``: force of actuator i on its piston along the leg axis, N;
        positive when it pushes the piston out.
    reactions : JointReactions or None
        Forces and moments in every joint, and the orientation-holding moment
        (None when computed with ``reactions=False``).
    multipliers : ndarray, shape (N, 9) or None
        Lagrange multipliers of eq. (19), when the method has them.
    model : Model or None
        The manipulator it was solved on (:meth:`summary` measures the stroke margins to
        its limits); None for a result built by hand.

    Notes
    -----
    ``result[10:20]``, ``result[mask]`` (boolean, shape (N,)) and ``result[indices]`` are
    the result of those samples; :meth:`to_dict` and :meth:`to_frame` give the columns
    ``upu3 solve`` writes.
    """

    method: str
    time: np.ndarray | None
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    joint_position: np.ndarray
    joint_velocity: np.ndarray
    joint_acceleration: np.ndarray
    force: np.ndarray
    reactions: JointReactions | None
    multipliers: np.ndarray | None = None
    model: Model | None = dataclasses.field(default=None, compare=False)

    def _reactions(self) -> JointReactions:
        if self.reactions is None:
            raise ValueError("this result was computed with reactions=False")
        return self.reactions

    @property
    def holding_moment(self) -> np.ndarray:
        """Moment about G an outside agent must apply to the platform to keep its
        orientation, N m; shape (N, 3). Zero when the joints hold it."""
        return self._reactions().holding_moment

    @property
    def yaw_moment(self) -> np.ndarray:
        """``M_yaw``: the z0 component of :attr:`holding_moment` (positive about +z0, the
        external moment required), N m; shape (N,)."""
        return self._reactions().holding_moment[:, 2]

    @property
    def power(self) -> np.ndarray:
        """``P_i = f_i v32_i``: power of each actuator, W; shape (N, 3)."""
        return self.force * self.joint_velocity[..., 2]

    @property
    def slider_position(self) -> np.ndarray:
        """``lambda32`` of legs A, B, C, m; shape (N, 3)."""
        return self.joint_position[..., 2]

    @property
    def slider_velocity(self) -> np.ndarray:
        """``v32`` of legs A, B, C, m/s; shape (N, 3)."""
        return self.joint_velocity[..., 2]

    @property
    def slider_acceleration(self) -> np.ndarray:
        """``gamma32`` of legs A, B, C, m/s^2; shape (N, 3)."""
        return self.joint_acceleration[..., 2]

    def summary(self, manipulator: Manipulator | Model | None = None) -> Sizing:
        """The sizing of each actuator along this run: peak |force|, RMS force, peak
        |power|, positive, negative and net work, peak slider speed and acceleration,
        stroke used and its margins to the manipulator's stroke limits
        (:func:`~upu3.dynamics.sizing.size_actuators`; needs two or more times).

        Parameters
        ----------
        manipulator : Manipulator or Model, optional
            The manipulator whose ``[limits] stroke`` gives ``stroke_margin_low`` and
            ``stroke_margin_high``, m; default the one this result was solved on
            (:attr:`model`; without either the margins are None).

        Returns
        -------
        Sizing
            ``.A``, ``.B``, ``.C`` (or ``["A"]``...), each an ``ActuatorSizing`` in SI
            units; ``.to_dict()`` is the JSON object of ``upu3 size``.
        """
        from .sizing import size_actuators

        return size_actuators(self, manipulator if manipulator is not None else self.model)

    def view(self) -> View:
        """Method, N, time span, which outputs, peak |f|, peak |P| and stroke per leg."""
        outputs = ["forces"] + ["reactions"] * (self.reactions is not None)
        outputs += ["multipliers"] * (self.multipliers is not None)
        slider = self.slider_position
        quantities = [("peak |f| N", peak(self.force)), ("peak |P| W", peak(self.power))]
        if len(self):
            quantities += [
                ("min lambda32 m", slider.min(axis=0)),
                ("max lambda32 m", slider.max(axis=0)),
            ]
        header, rows = leg_table(quantities, LEG_NAMES)
        title = f"InverseDynamicsResult: {len(self)} samples, method {self.method!r}"
        facts = [("time", span(self.time)), ("outputs", ", ".join(outputs))]
        return View(title, facts, header, rows)

    def to_dict(self) -> dict[str, np.ndarray]:
        """The columns ``upu3 solve`` writes, by name, each an array of shape (N,) (SI
        units, as in :data:`~upu3.io.tables.COLUMN_DOC`; ``t`` is NaN without times)."""
        from .columns import present_columns

        return {column.name: column.values(self) for column in present_columns(self)}

    def units(self) -> dict[str, str]:
        """The unit of each column of :meth:`to_dict`."""
        from .columns import present_columns

        return {column.name: column.unit for column in present_columns(self)}

    def to_frame(self) -> Any:
        """A pandas DataFrame: one row a sample, the columns of :meth:`to_dict` (those of
        ``upu3 solve``), their units in ``frame.attrs["units"]``. Needs pandas (imported
        here only)."""
        return data_frame(self.to_dict(), self.units(), "InverseDynamicsResult")

    def __getitem__(self, key: Any) -> InverseDynamicsResult:
        """The result of the samples ``key`` selects: a slice, a boolean mask of shape
        (N,), integer indices or one integer (a result of one sample)."""
        n = len(self)
        return InverseDynamicsResult(**select_fields(self, samples_selected(key, n), n))

    def __len__(self) -> int:
        return self.position.shape[0]


def assembled(cls: type, fields: dict[str, Any]) -> Any:
    """An instance of the frozen dataclass ``cls`` (a result class of this module, which
    has no ``__post_init__``) holding ``fields``, every one of its fields by name.

    The same object as ``cls(**fields)``, built without the generated ``__init__`` (which
    sets each field through ``object.__setattr__``: 3 us of a call of 10 on one sample).
    """
    if fields.keys() != cls.__dataclass_fields__.keys():  # type: ignore[attr-defined]
        raise TypeError(f"{cls.__name__}: fields {sorted(fields)} are not its fields")
    instance = object.__new__(cls)
    instance.__dict__.update(fields)
    return instance


class Gathered:
    """The results of consecutive pieces of a run of ``n`` samples, added one by one
    (:meth:`add`), as one :attr:`result`: a run of one piece is that piece; else each
    array is allocated once at its full size and filled piece by piece, so that no list
    of pieces is held (memory is the result's and one piece's)."""

    def __init__(self, n: int) -> None:
        self.n, self.start = n, 0
        self._first: InverseDynamicsResult | None = None
        self._whole: dict[str, object] = {}

    def add(self, piece: InverseDynamicsResult) -> None:
        if self._first is None and len(piece) == self.n:
            self._first = piece
            return
        if not self._whole:
            self._whole = _allocate(piece, self.n)
        _fill(self._whole, piece, slice(self.start, self.start + len(piece)))
        self.start += len(piece)

    @property
    def result(self) -> InverseDynamicsResult:
        if self._first is not None:
            return self._first
        fields = dict(self._whole)
        if fields["reactions"] is not None:
            fields["reactions"] = JointReactions(**fields["reactions"])
        return InverseDynamicsResult(**fields)


def gather_results(pieces: Iterable[InverseDynamicsResult], n: int) -> InverseDynamicsResult:
    """The results of consecutive pieces of a run as one result of ``n`` samples.

    Each array is allocated once at its full size and filled piece by piece, so that
    no list of pieces is held: memory is the result's and one piece's.

    Parameters
    ----------
    pieces : iterable of InverseDynamicsResult
        Of consecutive samples, ``n`` in all, of one method with the same outputs.
    n : int
        Samples in all.
    """
    gathered = Gathered(n)
    for piece in pieces:
        gathered.add(piece)
    return gathered.result


def _allocate(piece: InverseDynamicsResult, n: int) -> dict[str, object]:
    def empty(array: np.ndarray | None) -> np.ndarray | None:
        return None if array is None else np.empty((n, *array.shape[1:]), array.dtype)

    fields: dict[str, object] = {}
    for item in dataclasses.fields(piece):
        value = getattr(piece, item.name)
        if isinstance(value, JointReactions):
            fields[item.name] = {
                part.name: empty(getattr(value, part.name)) for part in dataclasses.fields(value)
            }
        elif isinstance(value, np.ndarray) or value is None:
            fields[item.name] = empty(value)
        else:
            fields[item.name] = value
    return fields


def _fill(whole: dict[str, object], piece: InverseDynamicsResult, part: slice) -> None:
    for name, target in whole.items():
        value = getattr(piece, name)
        if isinstance(target, dict):
            for field_name, array in target.items():
                array[part] = getattr(value, field_name)
        elif isinstance(target, np.ndarray):
            target[part] = value
