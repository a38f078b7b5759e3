"""The compiled kernel (upu3.dynamics.kernel) and the prepared solver (upu3.Solver) against
the readable NumPy reference (upu3.dynamics.reference), sample by sample; their errors,
warnings, reactions and threads."""

from __future__ import annotations

import re
import tracemalloc
import warnings

import numpy as np
import pytest
from conftest import assert_same_reaction, heavy_model, load_tool

import upu3
from upu3.analysis.sampling import random_manipulator, random_workspace_motion
from upu3.dynamics import threads as kernel_threads
from upu3.dynamics.kernel.algebra import _inverse

kernel_count = load_tool("kernel_count")

METHODS = ("recursive", "lagrange")
FIELDS = ("force", "joint_position", "joint_velocity", "joint_acceleration", "multipliers")
REACTIONS = (
    "base_force", "base_moment", "slider_force", "slider_moment", "platform_force",
    "platform_moment", "couple", "holding_moment",
)  # fmt: skip


def reference_inverse_dynamics(manipulator, position, velocity, acceleration, **options):
    """upu3.inverse_dynamics by the NumPy reference (``engine="reference"``): every check,
    the reference's numbers and words."""
    return upu3.inverse_dynamics(
        manipulator, position, velocity, acceleration, engine="reference", **options
    )


def _close(value, expected, name):
    # Per sample: 1e-12 of the largest entry of that sample (angles, rates and forces
    # of one sample are computed together and share its rounding).
    scale = np.abs(expected).reshape(len(expected), -1).max(axis=1)
    scale = scale.reshape((-1,) + (1,) * (expected.ndim - 1))
    assert np.all(np.abs(value - expected) <= 1e-12 * scale + 1e-300), name


def assert_same_as_reference(manipulator, samples, method, time=None):
    """Kernel and reference agree to 1e-12 of each output's scale, sample by sample, with
    and without the reactions."""
    args = (manipulator, samples.position, samples.velocity, samples.acceleration)
    full = upu3.inverse_dynamics(*args, method=method, times=time, reactions=True)
    reference_full = reference_inverse_dynamics(*args, method=method, times=time)
    for name in REACTIONS:
        value, expected = getattr(full.reactions, name), getattr(reference_full.reactions, name)
        # The holding moment and the couples are of the size of the platform's moments:
        # their scale is that of the leg-end forces' moments about G.
        scale = np.abs(reference_full.reactions.platform_force).max(axis=(1, 2))
        scale = scale.reshape((-1,) + (1,) * (expected.ndim - 1))
        assert np.all(np.abs(value - expected) <= 1e-12 * scale + 1e-300), name
    result = upu3.inverse_dynamics(*args, method=method, times=time, reactions=False)
    reference = reference_inverse_dynamics(*args, method=method, times=time, reactions=False)
    assert result.method == method and result.reactions is None
    for name in FIELDS:
        # The forces and joints do not depend on reactions=, bit for bit.
        if getattr(result, name) is not None:
            assert np.array_equal(getattr(result, name), getattr(full, name)), name
        value, expected = getattr(result, name), getattr(reference, name)
        if expected is None:
            assert value is None, name
            continue
        _close(value, expected, name)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", sorted(upu3.PAPER_CASES))
def test_kernel_matches_reference_on_the_paper_cases(paper_manipulator, method, case):
    motion = upu3.paper_motion(case, paper_manipulator)
    times = upu3.uniform_times(motion.duration, 401)
    samples = motion.evaluate(times)
    assert_same_as_reference(paper_manipulator, samples, method, time=times)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("base_axis", ["vertical", "tangent", "random"])
def test_kernel_matches_reference_on_random_manipulators_and_poses(rng, method, base_axis):
    for _ in range(4):
        m = random_manipulator(rng, base_axis)
        motion = random_workspace_motion(rng, m)
        samples = motion.evaluate(np.sort(rng.uniform(0.0, motion.duration, 200)))
        assert_same_as_reference(m, samples, method)


def _outcome(function, *args, **kwargs):
    """What a call gives: its warnings, then its error or its result."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = function(*args, **kwargs)
        except upu3.Upu3Error as error:
            result = (type(error).__name__, str(error))
    return [(w.category.__name__, _said(w.message)) for w in caught], result


def assert_same_words(got: tuple[str, str], expected: tuple[str, str]) -> None:
    """The same error in the same words; a force beyond the force limit names each
    engine's own numbers, which near a singularity (condition up to 1e6 here) agree to
    1e-16 * 1e6 relative, not bit for bit."""
    if expected[0] != "MotionError" or " N in magnitude (no machine's" not in expected[1]:
        assert got == expected
        return
    number = r"-?\d+\.?\d*(?:e[-+]?\d+)?"
    assert got[0] == expected[0]
    assert re.split(number, got[1]) == re.split(number, expected[1])
    np.testing.assert_allclose(
        [float(x) for x in re.findall(number, got[1])],
        [float(x) for x in re.findall(number, expected[1])],
        rtol=1e-9,
    )


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("base_axis", ["vertical", "tangent", "random"])
def test_kernel_and_reference_refuse_and_warn_alike_anywhere(rng, method, base_axis):
    # Poses drawn in a box twice the size of the workspace: some reachable, some not, some
    # near gimbal lock; a tight warning level so that some warn. Whatever the reference says
    # (result, warnings, error), the kernel says the same.
    limits = upu3.ConditionLimits(warning=20.0, error=1e6)
    outcomes = set()
    for _ in range(30):
        m = random_manipulator(rng, base_axis)
        n = int(rng.integers(1, 6))
        span = m.cylinder_length * np.array([1.0, 1.0, 1.0])
        p = m.central_position + rng.uniform(-1.0, 1.0, (n, 3)) * span
        if rng.uniform() < 0.5:  # one sample near the gimbal lock of leg k, by 10^-1 .. 10^-9
            k, i = int(rng.integers(3)), int(rng.integers(n))
            reach = m.piston_length + 0.5 * m.cylinder_length
            along = m.base_joints[k] + reach * m.base_axis_vectors[k] - m.platform_joint_offsets[k]
            p[i] = along + rng.normal(size=3) * 10.0 ** rng.uniform(-9.0, -1.0)
        v, a = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
        time = np.sort(rng.uniform(0.0, 5.0, n))
        args, options = (m, p, v, a), {"method": method, "times": time, "reactions": False}
        expected_warnings, expected = _outcome(
            reference_inverse_dynamics, *args, **options, condition_limits=limits
        )
        got_warnings, got = _outcome(
            upu3.inverse_dynamics, *args, **options, condition_limits=limits
        )
        assert got_warnings == expected_warnings
        if expected_warnings:
            outcomes.add("warned")
        if isinstance(expected, tuple):
            assert_same_words(got, expected)
            outcomes.add(expected[0])
        else:
            # Near the error limit (condition 1e6) rounding is amplified as much: 1e-16 * 1e6.
            scale = np.abs(expected.force).max()
            np.testing.assert_allclose(got.force, expected.force, rtol=0, atol=1e-9 * scale)
            outcomes.add("warned" if expected_warnings else "result")
    assert {"UnreachablePoseError", "SingularPoseError", "warned"} <= outcomes


def test_paper_forces_through_the_kernel(paper_manipulator):
    # docs/theory.md#reference-values: vertical example, each force -28.28 N at t = 0 and -33.27 N
    # at t = 3 s.
    motion = upu3.paper_motion("vertical", paper_manipulator)
    for method in METHODS:
        result = upu3.solve_motion(
            paper_manipulator, motion, [0.0, 3.0], method=method, reactions=False
        )
        np.testing.assert_allclose(result.force[0], -28.28, atol=0.005)
        np.testing.assert_allclose(result.force[1], -33.27, atol=0.005)


@pytest.mark.parametrize("method", METHODS)
def test_threads_do_not_change_the_results(paper_manipulator, method):
    motion = upu3.paper_motion("combined", paper_manipulator)
    s = motion.evaluate(
        upu3.uniform_times(motion.duration, 3 * kernel_threads.MIN_SAMPLES_PER_THREAD)
    )
    args = (paper_manipulator, s.position, s.velocity, s.acceleration)
    for reactions in (False, True):
        one = upu3.inverse_dynamics(*args, method=method, reactions=reactions, threads=1)
        two = upu3.inverse_dynamics(*args, method=method, reactions=reactions, threads=2)
        for name in FIELDS:
            if getattr(one, name) is not None:
                assert np.array_equal(getattr(one, name), getattr(two, name)), name
        for name in REACTIONS if reactions else ():
            assert_same_reaction(
                getattr(one.reactions, name), getattr(two.reactions, name), name, method
            )
    prepared = upu3.Solver(paper_manipulator, method=method, threads=3)
    assert np.array_equal(prepared.forces(s.position, s.velocity, s.acceleration), one.force)


def test_threads_must_be_a_positive_integer(paper_manipulator):
    pose = paper_manipulator.central_position
    for threads in (0, -1, 1.5, True, "2"):
        with pytest.raises(upu3.MotionError, match="threads = .*: must be an integer"):
            upu3.inverse_dynamics(
                paper_manipulator, pose, np.zeros(3), np.zeros(3), threads=threads
            )
        with pytest.raises(upu3.MotionError, match="threads"):
            upu3.Solver(paper_manipulator, threads=threads)


@pytest.mark.parametrize("method", METHODS)
def test_solver_forces_shapes_and_out(paper_manipulator, method):
    solver = upu3.Solver(paper_manipulator, method=method)
    motion = upu3.paper_motion("horizontal", paper_manipulator)
    s = motion.evaluate(np.linspace(0.0, motion.duration, 50))
    expected = reference_inverse_dynamics(
        paper_manipulator, s.position, s.velocity, s.acceleration, method=method, reactions=False
    ).force
    batch = solver.forces(s.position, s.velocity, s.acceleration)
    assert batch.shape == (50, 3)
    np.testing.assert_allclose(batch, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())
    out = np.empty((50, 3))
    assert solver.forces(s.position, s.velocity, s.acceleration, out=out) is out
    assert np.array_equal(out, batch)
    single = np.empty(3)
    for i in (0, 17, 49):
        assert solver.forces(s.position[i], s.velocity[i], s.acceleration[i], out=single) is single
        assert np.array_equal(single, batch[i])
        assert solver.forces(s.position[i], s.velocity[i], s.acceleration[i]).shape == (3,)
    # Lists and other dtypes are converted; a wrong out is refused.
    as_lists = solver.forces(s.position[3].tolist(), list(s.velocity[3]), s.acceleration[3])
    assert np.array_equal(as_lists, batch[3])
    for bad in (np.empty(3, dtype=np.float32), np.empty((2, 3)), np.empty((3, 3))[:, 0]):
        with pytest.raises(upu3.MotionError, match="out: expected"):
            solver.forces(s.position[0], s.velocity[0], s.acceleration[0], out=bad)


@pytest.mark.parametrize("method", METHODS)
def test_solver_forces_of_one_sample_without_out_take_the_single_sample_kernel(
    paper_manipulator, method, monkeypatch
):
    """Without ``out=`` one sample costs an allocation more, not a batch call: the batch
    loop (twenty arguments for numba to dispatch) is not run, and the forces are those of
    the call into a given out, bit for bit."""
    from upu3.dynamics import compiled

    solver = upu3.Solver(paper_manipulator, method=method)
    motion = upu3.paper_motion("combined", paper_manipulator)
    s = motion.evaluate(np.linspace(0.0, motion.duration, 20))
    given = [solver.forces(s.position[i], s.velocity[i], s.acceleration[i], out=np.empty(3))
             for i in range(20)]  # fmt: skip

    def no_batch(*args):
        raise AssertionError("the batch loop ran for one sample")

    monkeypatch.setattr(compiled, "run_batch", no_batch)
    for i in range(20):
        new = solver.forces(s.position[i], s.velocity[i], s.acceleration[i])
        assert new.shape == (3,) and new is not given[i]
        assert np.array_equal(new, given[i])
        as_lists = solver.forces(s.position[i].tolist(), list(s.velocity[i]), s.acceleration[i])
        assert np.array_equal(as_lists, given[i])
    with pytest.raises(upu3.MotionError, match="position"):  # still checked
        solver.forces(np.array([np.nan, 0.0, 0.5]), np.zeros(3), np.zeros(3))


def test_solver_forces_into_out_allocates_no_output(paper_manipulator):
    solver = upu3.Solver(paper_manipulator)
    motion = upu3.paper_motion("combined", paper_manipulator)
    n = 20000
    s = motion.evaluate(np.linspace(0.0, motion.duration, n))
    out = np.empty((n, 3))
    solver.forces(s.position, s.velocity, s.acceleration, out=out)  # warm up
    tracemalloc.start()
    try:
        solver.forces(s.position, s.velocity, s.acceleration, out=out)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < out.nbytes / 10  # no array of the batch's size was made


@pytest.mark.parametrize("method", METHODS)
def test_solver_solve_is_inverse_dynamics(paper_manipulator, method):
    motion = upu3.paper_motion("combined", paper_manipulator)
    times = np.linspace(0.0, motion.duration, 30)
    s = motion.evaluate(times)
    solved = upu3.Solver(paper_manipulator, method=method).solve(
        s.position, s.velocity, s.acceleration, times=times
    )
    direct = upu3.inverse_dynamics(
        paper_manipulator,
        s.position,
        s.velocity,
        s.acceleration,
        method=method,
        times=times,
        reactions=False,
    )
    for name in (*FIELDS, "time"):
        if getattr(direct, name) is not None:
            assert np.array_equal(getattr(solved, name), getattr(direct, name)), name
    np.testing.assert_array_equal(solved.power, direct.force * direct.joint_velocity[..., 2])
    one = upu3.Solver(paper_manipulator, method=method).solve(
        s.position[4], s.velocity[4], s.acceleration[4]
    )
    assert one.force.shape == (1, 3) and np.array_equal(one.force[0], direct.force[4])


def test_solver_refuses_bad_arguments(paper_manipulator):
    with pytest.raises(upu3.MotionError, match="method = 'euler': must be one of"):
        upu3.Solver(paper_manipulator, method="euler")
    with pytest.raises(upu3.MotionError, match="manipulator: expected a upu3.Manipulator"):
        upu3.Solver("paper")
    with pytest.raises(upu3.MotionError, match="condition_limits: expected"):
        upu3.Solver(paper_manipulator, condition_limits=1e3)
    solver = upu3.Solver(paper_manipulator)
    with pytest.raises(upu3.MotionError, match=r"velocity: shape \(2, 3\) does not match"):
        solver.forces(np.zeros((3, 3)), np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(upu3.MotionError, match=r"position: expected shape \(N, 3\)"):
        solver.forces(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)))


def _message(function, *args, **kwargs) -> tuple[type, str]:
    """The error ``function(*args, **kwargs)`` raises: its type and words."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", upu3.NearSingularWarning)
        try:
            function(*args, **kwargs)
        except upu3.Upu3Error as error:
            return type(error), str(error)
    raise AssertionError("no error raised")


def _bad_batches(m):
    """(name, position, velocity, acceleration) batches that the reference refuses."""
    motion = upu3.paper_motion("combined", m)
    s = motion.evaluate(np.linspace(0.0, motion.duration, 40))
    p, v, a = (np.array(x) for x in (s.position, s.velocity, s.acceleration))
    lock = m.base_joints[0] - m.platform_joint_offsets[0] + np.array([0.0, 0.0, 0.8])
    cases = []
    for name, array, index, value in (
        ("nan position", p, (7, 1), np.nan),
        ("inf velocity", v, (30, 2), np.inf),
        ("nan acceleration", a, (0, 0), np.nan),
        ("unreachable far", p, (12, 2), 5.0),
        ("unreachable near", p, (25, 2), 0.05),
    ):
        changed = [p.copy(), v.copy(), a.copy()]
        changed[[id(p), id(v), id(a)].index(id(array))][index] = value
        cases.append((name, *changed))
    locked = p.copy()
    locked[19] = lock
    cases.append(("gimbal lock", locked, v, a))
    # Unreachable at sample 3 and in gimbal lock at sample 30: the reference names the lock.
    both = locked.copy()
    both[19] = p[19]
    both[30] = lock
    both[3, 2] = 5.0
    cases.append(("lock after unreachable", both, v, a))
    return cases


@pytest.mark.parametrize("method", METHODS)
def test_errors_have_the_reference_words(paper_manipulator, method):
    m = paper_manipulator
    times = np.linspace(0.0, 2.0, 40)
    solver = upu3.Solver(m, method=method)
    out = np.empty(3)
    for name, p, v, a in _bad_batches(m):
        for time in (None, times):
            options = {"method": method, "times": time, "reactions": False}
            expected = _message(reference_inverse_dynamics, m, p, v, a, **options)
            assert _message(upu3.inverse_dynamics, m, p, v, a, **options) == expected
        expected = _message(reference_inverse_dynamics, m, p, v, a, method=method, reactions=False)
        assert _message(solver.forces, p, v, a) == expected, name
        i = {"nan position": 7, "gimbal lock": 19, "unreachable far": 12}.get(name)
        if i is not None:  # the single-sample call, too (its sample is number 0)
            single = _message(reference_inverse_dynamics, m, p[i], v[i], a[i], method=method)
            assert _message(solver.forces, p[i], v[i], a[i], out=out) == single, name


def _near_singular_manipulator():
    # Short pistons let the platform rise to the base plane, where the legs are coplanar.
    return upu3.Manipulator(
        base_axis="tangent", piston_length=0.2, piston_com=0.1, piston_inertia=(0.02, 0.02, 0.001)
    )


@pytest.mark.parametrize("method", METHODS)
def test_parallel_singularity_and_its_warning_have_the_reference_words(method):
    m = _near_singular_manipulator()
    heights = np.array([0.8, 0.5, 1e-4, 0.3, 1e-5, 0.0, 0.6])
    pose = np.stack([np.zeros(7), np.zeros(7), heights], -1)
    zero = np.zeros((7, 3))
    for stop in (5, 7):  # two samples near coplanar; then also the singular one
        args = (m, pose[:stop], zero[:stop], zero[:stop])

        def record(function, args=args):
            error = []
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                try:
                    function(*args, method=method, reactions=False)
                except upu3.Upu3Error as raised:
                    error.append((type(raised).__name__, str(raised)))
            return [(w.category.__name__, _said(w.message)) for w in caught] + error

        expected = record(reference_inverse_dynamics)
        # It warns (the actuation and, these being tangent axes, the constraint
        # conditions); with the singular pose it raises instead (errors come first).
        assert expected and (expected[-1][0] == "SingularPoseError") == (stop == 7)
        assert any("parallel singularity" in text for _, text in expected)
        assert record(upu3.inverse_dynamics) == expected


def _refused_poses(m):
    """(kind, words, manipulator, position, velocity, acceleration, limits, methods): a
    batch of every kind of pose the kernel refuses, made to fail as the tests above make
    them (``words``: a phrase that only that kind's message holds)."""
    batches = {name: batch for name, *batch in _bad_batches(m)}
    heights = np.array([0.8, 0.5, 1e-4, 0.3, 1e-5, 0.0, 0.6])
    coplanar = np.stack([np.zeros(7), np.zeros(7), heights], -1)
    # Base axes tilted 1e-11 rad from the vertical, each towards its own leg (as in
    # tests/test_singularities.py): the constraint couples nearly coplanar.
    alpha = np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])
    radial = np.stack([np.cos(alpha), np.sin(alpha), np.zeros(3)], -1)
    axes = np.array([0.0, 0.0, -1.0]) * np.cos(1e-11) + radial * np.sin(1e-11)
    tilted = upu3.Manipulator(base_axis=[tuple(a) for a in axes])
    central = tilted.central_position[None]
    # Vertical axes and short pistons: at G = 0 the legs lie in the base plane, so the
    # matrix of eq. (8) is singular in the kernel's arithmetic (the limits allowing any
    # condition number, no earlier check refuses it).
    flat = upu3.Manipulator(piston_length=0.2, piston_com=0.1, piston_inertia=(0.02, 0.02, 0.001))
    zero = np.zeros((7, 3))
    default, unlimited = upu3.ConditionLimits(), upu3.ConditionLimits(warning=np.inf, error=np.inf)
    return [
        ("gimbal", "gimbal lock", m, *batches["gimbal lock"], default, METHODS),
        ("slider below", "is below 0", m, *batches["unreachable near"], default, METHODS),
        ("slider above", "is above cylinder_length", m, *batches["unreachable far"], default,
         METHODS),
        ("actuation", "directions are coplanar", _near_singular_manipulator(), coplanar, zero,
         zero, default, METHODS),
        ("constraint", "constraint singularity", tilted, central, 0 * central, 0 * central,
         default, METHODS),
        ("eq. (8)", "cannot be inverted", flat, zero[:1], zero[:1], zero[:1], unlimited,
         ("recursive",)),
    ]  # fmt: skip


def test_the_compiled_path_words_refused_poses_without_the_reference(
    paper_manipulator, monkeypatch
):
    """Every kind of refused pose is raised by the compiled path from the kernel's report,
    in the reference's class and words, with the reference made to fail if it is called."""
    from upu3.dynamics import core, reference, report_words
    from upu3.kinematics.virtual import virtual_message, virtual_velocities

    times = np.linspace(0.0, 3.9, 40)
    cases = _refused_poses(paper_manipulator)
    expected = {}
    for kind, words, m, p, v, a, limits, methods in cases:
        for method in methods:
            for time in (None, times[: len(p)]):
                options = {
                    "method": method,
                    "times": time,
                    "condition_limits": limits,
                    "reactions": False,
                }
                if kind == "eq. (8)":  # the reference's LU inverts what the kernel cannot:
                    # its words are those of virtual_velocities on a singular matrix
                    raised = _message(virtual_velocities, np.zeros((1, 3, 3, 3)), time)
                    assert raised == (upu3.SingularPoseError, virtual_message(0, time))
                else:
                    raised = _message(reference_inverse_dynamics, m, p, v, a, **options)
                assert words in raised[1], (kind, raised)
                expected[kind, method, time is None] = raised

    def forbidden(*args, **kwargs):
        raise AssertionError("the compiled path called the reference")

    for name in METHODS:
        monkeypatch.setitem(report_words.REFERENCES, name, forbidden)
        monkeypatch.setitem(
            core.METHODS, name, core.Method(name, forbidden, core.METHODS[name].compiled)
        )
    monkeypatch.setattr(reference, "solve_kinematics", forbidden)
    monkeypatch.setattr(reference, "lagrange_inverse_dynamics", forbidden)
    for kind, _, m, p, v, a, limits, methods in cases:
        for method in methods:
            for time in (None, times[: len(p)]):
                options = {
                    "method": method,
                    "times": time,
                    "condition_limits": limits,
                    "reactions": False,
                }
                raised = _message(upu3.inverse_dynamics, m, p, v, a, **options)
                assert raised == expected[kind, method, time is None], (kind, method)
            solver = upu3.Solver(m, method=method, condition_limits=limits)
            assert _message(solver.forces, p, v, a) == expected[kind, method, True], kind


@pytest.mark.parametrize("method", METHODS)
def test_refused_poses_in_later_blocks_have_the_same_words_on_threads(paper_manipulator, method):
    """A batch shared by threads is merged block by block: a refusal names the first
    refused sample of the whole batch, its leg and value, as one run over it does."""
    m = paper_manipulator
    motion = upu3.paper_motion("combined", m)
    s = motion.evaluate(
        upu3.uniform_times(motion.duration, 3 * kernel_threads.MIN_SAMPLES_PER_THREAD)
    )
    p, v, a = (np.array(x) for x in (s.position, s.velocity, s.acceleration))
    lock = m.base_joints[0] - m.platform_joint_offsets[0] + np.array([0.0, 0.0, 0.8])
    far, locked = p.copy(), p.copy()
    far[[3100, 5000], 2] = (4.0, 5.0)  # sliders above l2 in two blocks: the first named
    locked[[4000, 5500]] = lock
    for position in (far, locked):
        expected = _message(reference_inverse_dynamics, m, position, v, a, method=method)
        for threads in (1, 2):
            raised = _message(
                upu3.inverse_dynamics, m, position, v, a, method=method, threads=threads
            )
            assert raised == expected, threads
    assert "sample 3100" in _message(upu3.inverse_dynamics, m, far, v, a, threads=2)[1]


def test_gimbal_warning_has_the_reference_words(paper_manipulator):
    m = paper_manipulator
    lock = m.base_joints[0] - m.platform_joint_offsets[0] + np.array([0.0, 0.0, 0.8])
    pose = np.array([m.central_position, lock + [1e-4, 0.0, 0.0], lock + [0.0, 2e-4, 0.0]])
    limits = upu3.ConditionLimits(warning=100.0)
    for method in METHODS:
        messages = []
        for function in (reference_inverse_dynamics, upu3.inverse_dynamics):
            with pytest.warns(upu3.NearSingularWarning) as caught:
                function(m, pose, np.zeros((3, 3)), np.zeros((3, 3)), method=method,
                         times=[0.0, 1.0, 2.0], reactions=False,
                         condition_limits=limits)  # fmt: skip
            messages.append([_said(w.message) for w in caught])
        assert messages[0] == messages[1]
        assert "2 sample(s) beyond the limit" in messages[0][0]


def test_warnings_point_at_the_caller(paper_manipulator):
    m = paper_manipulator
    lock = m.base_joints[0] - m.platform_joint_offsets[0] + np.array([0.0, 0.0, 0.8])
    pose = lock + [1e-4, 0.0, 0.0]
    zero = np.zeros(3)
    limits = upu3.ConditionLimits(warning=100.0)
    solver = upu3.Solver(m, condition_limits=limits)
    for call in (
        lambda: upu3.inverse_dynamics(
            m, pose, zero, zero, reactions=False, condition_limits=limits
        ),
        lambda: solver.forces(pose, zero, zero, out=np.empty(3)),
        lambda: solver.forces(pose, zero, zero),
        lambda: solver.forces(pose.tolist(), zero, zero),
        lambda: solver.forces(pose[None], zero[None], zero[None]),
        lambda: solver.solve(pose, zero, zero),
    ):
        with pytest.warns(upu3.NearSingularWarning, match="gimbal lock") as caught:
            call()
        assert [w.filename for w in caught] == [__file__]


def test_overflow_has_the_reference_words():
    heavy = {"platform_mass": 1e9, "cylinder_mass": 1e9, "piston_mass": 1e9}
    inertia = {"cylinder_inertia": (1e9, 1e9, 1e9), "piston_inertia": (1e9, 1e9, 1e9)}
    m = heavy_model({**heavy, **inertia})
    pose = np.array([m.central_position] * 3)
    acceleration = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1e302], [0.0, 0.0, 1.0]])
    for method in METHODS:
        args = (m, pose, np.zeros((3, 3)), acceleration)
        expected = _message(reference_inverse_dynamics, *args, method=method, reactions=False)
        assert "overflows floating point" in expected[1]
        got = _message(upu3.inverse_dynamics, *args, method=method, reactions=False)
        assert got == expected


def test_operation_counts_count_each_operation(paper_manipulator):
    # The 3x3 inverse: 9 cofactors (2 mul, 1 sub), det (3 mul, 2 add), 1 / det, 9 scalings,
    # ||adj||^2 (9 mul, 8 add).
    counted = kernel_count._Counted
    counted.counts = {}
    matrix = tuple(counted(v) for v in (2.0, 1.0, 0.0, 0.5, 3.0, 1.0, 0.0, 1.0, 4.0))
    inverse, _, _ = getattr(_inverse, "py_func", _inverse)(matrix)
    assert counted.counts == {"mul": 18 + 3 + 9 + 9, "add": 9 + 2 + 8, "div": 1}
    np.testing.assert_allclose(
        np.array([v.value for v in inverse]).reshape(3, 3),
        np.linalg.inv(np.array([v.value for v in matrix]).reshape(3, 3)),
    )
    recursive = kernel_count.count_operations(paper_manipulator, "recursive")
    lagrange = kernel_count.count_operations(paper_manipulator, "lagrange")
    with_reactions = kernel_count.count_operations(paper_manipulator, "recursive", True)
    assert with_reactions["total"] > recursive["total"]
    assert recursive["total"] == sum(
        v for k, v in recursive.items() if k not in ("total", "compare")
    )
    assert "sin" not in recursive and lagrange["sin"] > 0  # the recursive method has no trig


def _said(warning: Warning) -> str:
    """A warning's full sentence: a near-singular pose's detail, else its message."""
    return getattr(warning, "detail", None) or str(warning)
