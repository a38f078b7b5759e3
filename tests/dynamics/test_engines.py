"""Cross-checks by external engines: MuJoCo (the exported model) and Pinocchio.

Behind the optional extra ``upu3[engines]``; skipped with a reason without it.
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest
from conftest import LIMITED_DESIGNER_TOML, run
from scipy.interpolate import CubicSpline

import upu3
from upu3.io.mjcf import mjcf
from upu3.simulation.forces import ForceTable
from upu3.simulation.forward import simulate

T = np.linspace(0.0, 3.0, 301)


def _mujoco():
    return pytest.importorskip("mujoco", reason="MuJoCo cross-check needs upu3[engines]")


def _run_mujoco(mujoco, manipulator, forces, duration=3.0, every=100):
    """Drive the exported model with the force spline; sample G and the yaw every
    ``every`` steps. The control holds over a step, so it takes the mid-step value."""
    model = mujoco.MjModel.from_xml_string(mjcf(manipulator))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    platform = model.body("platform").id
    dt = model.opt.timestep
    steps = int(round(duration / dt))
    position, yaw = [], []
    for k in range(steps + 1):
        if k % every == 0:
            position.append(data.xpos[platform].copy())
            quat = data.xquat[platform]
            yaw.append(2.0 * np.arctan2(quat[3], quat[0]))
        if k == steps:
            break
        data.ctrl[:] = forces(data.time + dt / 2)
        mujoco.mj_step(model, data)
    return np.array(position), np.array(yaw), model, data


@pytest.mark.parametrize("axis", ["tangent", "vertical"])
def test_exported_model_is_assembled_and_named(axis):
    mujoco = _mujoco()
    m = upu3.Manipulator(base_axis=axis)
    model = mujoco.MjModel.from_xml_string(mjcf(m))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert [model.actuator(k).name for k in range(model.nu)] == ["A", "B", "C"]
    assert np.all(model.actuator_gear[:, 0] == 1.0)
    np.testing.assert_allclose(data.xpos[model.body("platform").id], m.central_position)
    assert np.max(np.abs(data.efc_pos)) < 1e-12  # the loops close at qpos0
    total = sum(model.body_mass)
    np.testing.assert_allclose(
        total, m.platform_mass + 3 * (m.cylinder_mass + m.piston_mass), rtol=1e-12
    )
    np.testing.assert_allclose(model.opt.gravity, [0.0, 0.0, m.gravity])


# The designer of issue 18: tangent axes, a stroke short of the cylinder, +-40 deg joints.
LIMITED = LIMITED_DESIGNER_TOML


def _fall(mujoco, text: str, duration: float = 0.8):
    """The exported model of ``text`` left to fall under gravity (zero actuator forces):
    the largest slider position lambda32 and base angle phi10 (deg) on the way, and
    their values at the end (sliders, then phi10 and phi21 of each leg)."""
    model = mujoco.MjModel.from_xml_string(text)
    data = mujoco.MjData(model)
    slides = [model.jnt_qposadr[model.joint(f"slide_{n}").id] for n in "ABC"]
    phi10 = [model.jnt_qposadr[model.joint(f"base_{n}_1").id] for n in "ABC"]
    phi21 = [model.jnt_qposadr[model.joint(f"base_{n}_2").id] for n in "ABC"]
    highest_slide = highest_phi10 = -np.inf
    for _ in range(int(round(duration / model.opt.timestep))):
        mujoco.mj_step(model, data)
        highest_slide = max(highest_slide, data.qpos[slides].max())
        highest_phi10 = max(highest_phi10, np.degrees(data.qpos[phi10]).max())
    end = (data.qpos[slides], np.degrees(data.qpos[phi10]), np.degrees(data.qpos[phi21]))
    return model, highest_slide, highest_phi10, end


def test_mjcf_carries_the_limits_and_mujoco_stops_at_the_stroke(capsys, tmp_path):
    """#18 item 17: ``upu3 export mjcf`` writes [limits] as joint ranges; falling under
    gravity with no actuator force, the sliders run out to the stroke's end, 0.53 m (not
    the cylinder's 0.55 m, nor beyond: MuJoCo has no cylinder end) and stop there."""
    mujoco = _mujoco()
    config, xml = tmp_path / "m.toml", tmp_path / "m.xml"
    config.write_text(LIMITED)
    status, _, err = run(capsys, "export", "mjcf", "--config", str(config), "-o", str(xml))
    assert status == 0, err
    m = upu3.Manipulator.from_toml(config)
    offset = m.initial_slider  # a slide's qpos is lambda32 less its central value
    model, highest, _, (sliders, phi10, phi21) = _fall(mujoco, xml.read_text())
    for name in "ABC":
        slide, first, second = (
            model.joint(f"slide_{name}"),
            model.joint(f"base_{name}_1"),
            model.joint(f"base_{name}_2"),
        )
        assert slide.limited[0] and first.limited[0] and second.limited[0]
        np.testing.assert_allclose(slide.range, [0.02 - offset, 0.53 - offset], rtol=1e-15)
        np.testing.assert_allclose(first.range, np.radians([-40.0, 40.0]), rtol=1e-15)
        np.testing.assert_allclose(second.range, np.radians([-40.0, 40.0]), rtol=1e-15)
        assert not model.joint(f"platform_{name}_1").limited[0]  # no [limits] entry
    assert highest + offset < 0.53 + 5e-4  # stiff: under half a millimetre past
    np.testing.assert_allclose(sliders + offset, 0.53, atol=1e-4)
    assert np.all(np.abs(phi10) < 40.0) and np.all(np.abs(phi21) < 40.0)


def test_mujoco_stops_a_base_hinge_at_its_angle_limit():
    """A tighter phi10 range (+-5 deg; the fall turns phi10 to 11 deg without it): MuJoCo
    stops the hinge there, and the sliders short of the stroke's end."""
    mujoco = _mujoco()
    text = LIMITED.replace("phi10_deg = [-40, 40]", "phi10_deg = [-5.0, 5.0]")
    m = upu3.Manipulator.from_mapping(tomllib.loads(text))
    _, _, highest, (sliders, phi10, _) = _fall(mujoco, mjcf(m))
    assert highest < 5.0 + 0.01
    np.testing.assert_allclose(phi10, 5.0, atol=1e-3)
    assert np.all(sliders + m.initial_slider < 0.5)
    free = upu3.Manipulator.from_mapping(tomllib.loads(LIMITED))
    assert _fall(mujoco, mjcf(free))[2] > 10.0  # the +-40 deg range leaves it free to 11


@pytest.mark.parametrize("case", ["vertical", "horizontal", "combined"])
def test_mujoco_follows_the_path_under_upu3_forces_tangent_axes(case):
    mujoco = _mujoco()
    m = upu3.Manipulator(base_axis="tangent")
    prescribed = upu3.solve_motion(m, upu3.paper_motion(case, m), T)
    position, yaw, *_ = _run_mujoco(mujoco, m, CubicSpline(T, prescribed.force, axis=0))
    assert np.max(np.linalg.norm(position - prescribed.position, axis=1)) < 1e-3  # issue: 1 mm
    assert np.max(np.linalg.norm(position - prescribed.position, axis=1)) < 1e-6  # as built
    assert np.max(np.abs(yaw)) < 1e-6


@pytest.mark.parametrize("case", ["vertical", "horizontal"])
def test_mujoco_turns_as_upu3_simulation_says_vertical_axes(case, stored_simulate):
    mujoco = _mujoco()
    m = upu3.Manipulator.paper()
    prescribed = upu3.solve_motion(m, upu3.paper_motion(case, m), T)
    table = ForceTable(T, prescribed.force)
    ours = stored_simulate(m, table, times=T)  # tests/simulation/test_forward.py's too
    position, yaw, *_ = _run_mujoco(mujoco, m, CubicSpline(T, prescribed.force, axis=0))
    assert np.max(np.abs(yaw)) > np.radians(30)  # both see the platform turn, far
    np.testing.assert_allclose(yaw, ours.yaw, rtol=0, atol=1e-5)
    np.testing.assert_allclose(position, ours.position, rtol=0, atol=1e-6)


def test_independent_force_table_stays_within_5_mm():
    """A force table computed here (by the Lagrange method, with its own rates) fed to the
    MuJoCo model and to upu3 simulate, tangent axes."""
    mujoco = _mujoco()
    m = upu3.Manipulator(base_axis="tangent")
    prescribed = upu3.solve_motion(m, upu3.paper_motion("combined", m), T, method="lagrange")
    ours = simulate(m, ForceTable(T, prescribed.force), times=T[::100])
    np.testing.assert_allclose(ours.position, prescribed.position[::100], atol=1e-5)
    position, *_ = _run_mujoco(mujoco, m, CubicSpline(T, prescribed.force, axis=0))
    assert np.max(np.linalg.norm(position - prescribed.position, axis=1)) < 5e-3


def _pinocchio_peer():
    pytest.importorskip("pinocchio", reason="Pinocchio cross-check needs upu3[engines]")
    from upu3.peers import pinocchio_3upu

    return pinocchio_3upu


@pytest.mark.parametrize("axis", ["vertical", "tangent"])
@pytest.mark.parametrize("case", list(upu3.PAPER_CASES))
def test_pinocchio_rnea_with_loop_constraints_agrees(axis, case):
    peer_module = _pinocchio_peer()
    m = upu3.Manipulator(base_axis=axis)
    peer = peer_module.build(m)
    s = upu3.paper_motion(case, m).evaluate(np.linspace(0.0, 3.0, 13))
    for p in s.position:  # the tree, posed from upu3's joint angles, closes its loops
        assert peer_module.loop_residual(peer, peer_module.configuration(peer, m, p)) < 1e-12
    forces, yaw_moment = peer_module.inverse_dynamics(
        peer, m, s.position, s.velocity, s.acceleration
    )
    for method in upu3.METHODS:
        ours = upu3.inverse_dynamics(m, s.position, s.velocity, s.acceleration, method=method)
        np.testing.assert_allclose(forces, ours.force, rtol=0, atol=1e-8)
        np.testing.assert_allclose(yaw_moment, ours.yaw_moment, rtol=0, atol=1e-8)


def test_pinocchio_agrees_on_a_random_manipulator():
    peer_module = _pinocchio_peer()
    from upu3.analysis.sampling import random_manipulator, random_motion

    rng = np.random.default_rng(5)
    for axis in ("vertical", "tangent", "random"):
        m = random_manipulator(rng, axis)
        s = random_motion(rng, m).evaluate(np.linspace(0.0, 1.0, 5))
        forces, _ = peer_module.inverse_dynamics(
            peer_module.build(m), m, s.position, s.velocity, s.acceleration
        )
        ours = upu3.inverse_dynamics(m, s.position, s.velocity, s.acceleration)
        np.testing.assert_allclose(forces, ours.force, rtol=0, atol=1e-8)


def test_identification_from_forces_pinocchio_computes():
    """The base parameters identified from the forces of an independent model (the
    Pinocchio peer, with other masses and inertias) are its own, to 1e-6."""
    import dataclasses

    peer_module = _pinocchio_peer()
    nominal = upu3.Manipulator()
    real = dataclasses.replace(
        nominal, cylinder_mass=1.3, piston_mass=0.9, platform_mass=6.2, cylinder_com=0.45,
        piston_com=0.32, cylinder_inertia=(0.012, 0.36, 0.35), piston_inertia=(0.3, 0.31, 0.012),
    )  # fmt: skip
    t = np.linspace(0.0, 3.0, 61)
    w, amplitude = 2 * np.pi * np.array([0.7, 1.1, 0.9]), np.array([0.04, 0.04, 0.05])
    angle = w * t[:, None] + np.array([0.0, 1.0, 2.0])
    p = nominal.central_position + amplitude * (np.sin(angle) - np.sin(angle[0]))
    v, a = amplitude * w * np.cos(angle), -amplitude * w**2 * np.sin(angle)
    forces, _ = peer_module.inverse_dynamics(peer_module.build(real), real, p, v, a)
    found = upu3.identify(nominal, t, forces, positions=p, velocities=v, accelerations=a)
    true_base = found.base.matrix @ upu3.parameters(real)[0]
    np.testing.assert_allclose(found.base_values, true_base, rtol=1e-6, atol=1e-7)
