"""Stiffness, natural frequencies, clearance and buckling, each against physics worked out
here: the definition's finite differences, the kinetic energy of every body
(tests/physics.py), brute-force distances, Euler's formula by hand."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import one_line_error, run, write_file
from physics import leg_geometry, mechanical_energy

import upu3
from upu3.analysis.clearance import buckling_margin, leg_clearance, segment_distance
from upu3.analysis.structure import stiffness
from upu3.kinematics.velocity import solve_kinematics

SPRINGS = (2.0e6, 3.0e6, 2.5e6)  # N/m, different on each leg
STRUCTURE = {
    "actuator_stiffness": SPRINGS,
    "cylinder_radius": 0.03,
    "piston_radius": 0.015,
    "rod_diameter": 0.02,
}


def _manipulator(axis: str = "vertical", **values) -> upu3.Manipulator:
    return upu3.Manipulator(base_axis=axis, structure=STRUCTURE, **values)


def _poses(m: upu3.Manipulator, rng, n: int = 4) -> np.ndarray:
    return m.central_position + rng.uniform(-0.06, 0.06, (n, 3))


def _holding_force(m, position, preload, rest_length) -> np.ndarray:
    """W(G) = -sum f_i u_i with f_i = f0_i - k_i (L_i - L0_i): the force that holds the
    platform at ``position`` (3,), from the definition alone."""
    leg = position + m.platform_joint_offsets - m.base_joints
    length = np.linalg.norm(leg, axis=-1)
    force = preload - np.array(SPRINGS) * (length - rest_length)
    return -(force[:, None] * leg / length[:, None]).sum(0)


@pytest.mark.parametrize("axis", ["vertical", "tangent"])
def test_stiffness_is_the_derivative_of_the_holding_force(axis, rng):
    """K against central differences (1e-6 m) of W(G), preloaded by a moving sample's
    forces and an external load; K symmetric."""
    m = _manipulator(axis)
    position = _poses(m, rng)
    velocity, acceleration = rng.normal(0, 0.3, (2, 4, 3))
    load = rng.normal(0, 200.0, (4, 3))
    result = stiffness(m, position, velocity, acceleration, load, engine="reference")
    h = 1e-6
    for n in range(4):
        rest = np.linalg.norm(position[n] + m.platform_joint_offsets - m.base_joints, axis=-1)
        columns = [
            (
                _holding_force(m, position[n] + h * e, result.force[n], rest)
                - _holding_force(m, position[n] - h * e, result.force[n], rest)
            )
            / (2 * h)
            for e in np.eye(3)
        ]
        difference = np.stack(columns, -1)
        scale = np.abs(result.stiffness[n]).max()
        assert np.allclose(result.stiffness[n], difference, rtol=0, atol=1e-7 * scale)
        assert np.allclose(result.stiffness[n], result.stiffness[n].T, rtol=0, atol=1e-9 * scale)
    assert np.any(np.abs(result.force) > 50.0)  # a real preload: the geometric term counts


def test_without_preload_the_stiffness_is_jt_k_j(rng):
    """No gravity, at rest: no force, and K = J^T diag(k) J with J = d lambda32 / d G."""
    m = _manipulator(gravity=0.0)
    position = _poses(m, rng)
    result = stiffness(m, position, engine="reference")
    assert np.all(result.force == 0.0)
    jacobian = solve_kinematics(m, position, 0 * position, 0 * position).q_inverse[..., 2, :]
    expected = np.einsum("nli,l,nlj->nij", jacobian, np.array(SPRINGS), jacobian)
    scale = np.abs(expected).max()
    assert np.allclose(result.stiffness, expected, rtol=0, atol=1e-14 * scale)
    values = np.einsum("nij,njk->nik", result.stiffness, result.eigenvectors)
    assert np.allclose(values, result.eigenvectors * result.eigenvalues[:, None, :], rtol=1e-12)
    assert np.all(np.diff(result.eigenvalues, axis=1) >= 0)
    identity = np.einsum("nij,njk->nik", result.stiffness, result.compliance)
    assert np.allclose(identity, np.eye(3), atol=1e-12)


def test_with_massless_legs_the_frequencies_are_those_of_the_platform(rng):
    """Legs of 1e-9 kg: sqrt(eig(K) / m_platform) / 2 pi, the modes K's eigenvectors."""
    m = _manipulator(
        cylinder_mass=1e-9, piston_mass=1e-9, cylinder_inertia=(1e-12, 1e-9, 1e-9),
        piston_inertia=(1e-9, 1e-9, 1e-12),
    )  # fmt: skip
    result = stiffness(m, _poses(m, rng), engine="reference")
    expected = np.sqrt(result.eigenvalues / m.platform_mass) / (2 * math.pi)
    assert np.allclose(result.frequencies_hz, expected, rtol=1e-8, atol=0)
    alignment = np.abs(np.einsum("nik,nik->nk", result.modes, result.eigenvectors))
    assert np.allclose(alignment, 1.0, atol=1e-6)


@pytest.mark.parametrize("axis", ["vertical", "tangent"])
def test_the_mass_matrix_is_the_kinetic_energy_of_every_body(axis, rng):
    """v^T M_x v / 2 against the kinetic energy of the platform, cylinders and pistons
    computed from first principles; the frequencies solve det(K - w^2 M_x) = 0."""
    m = _manipulator(axis)
    position = _poses(m, rng)
    result = stiffness(m, position, engine="reference")
    for _ in range(3):
        v = rng.normal(size=(4, 3))
        kinetic = mechanical_energy(m, position, v) - mechanical_energy(m, position, 0 * v)
        quadratic = 0.5 * np.einsum("ni,nij,nj->n", v, result.mass_matrix, v)
        assert np.allclose(quadratic, kinetic, rtol=1e-12, atol=0)
    omega2 = (2 * math.pi * result.frequencies_hz) ** 2
    for n in range(4):
        for k in range(3):
            residual = (result.stiffness[n] - omega2[n, k] * result.mass_matrix[n]) @ result.modes[
                n, :, k
            ]
            assert np.linalg.norm(residual) < 1e-9 * np.abs(result.stiffness[n]).max()
    assert np.all(result.mass_matrix[:, 0, 0] > m.platform_mass)  # the legs weigh in


def test_the_deflection_shortens_each_leg_by_its_force_over_its_stiffness(rng):
    """At G + delta every leg is shorter by f / k (to first order in delta), and an
    external load is held: -sum (f - f_static) u = load."""
    m = _manipulator("tangent")
    position = _poses(m, rng)
    load = rng.normal(0, 1000.0, (4, 3))
    static = stiffness(m, position, engine="reference")
    loaded = stiffness(m, position, load=load, engine="reference")
    _, _, u, _, _ = leg_geometry(m, position, 0 * position)
    held = -np.einsum("nl,nli->ni", loaded.force - static.force, u)
    assert np.allclose(held, load, rtol=1e-12, atol=1e-9)
    for result in (static, loaded):
        _, _, _, _, before = leg_geometry(m, position, 0 * position)
        _, _, _, _, after = leg_geometry(m, position + result.deflection, 0 * position)
        change = after - before
        expected = -result.force / np.array(SPRINGS)
        second_order = np.abs(result.deflection).max() ** 2 / 0.5  # |delta|^2 / L
        assert np.allclose(change, expected, rtol=0, atol=second_order)
        assert np.abs(expected).max() > 50 * second_order


def test_segment_distance_against_sampled_points(rng):
    """Random, parallel, crossing and degenerate segments: the distance is at most the
    closest pair of 400 points sampled on each, and within their spacing of it."""
    p1, q1, p2, q2 = rng.normal(size=(4, 20, 3))
    q2[:5] = p2[:5] + (q1[:5] - p1[:5]) * 0.7  # parallel
    q1[5:8] = p1[5:8]  # a point
    q2[8:10] = p2[8:10]
    exact = segment_distance(p1, q1, p2, q2)
    s = np.linspace(0.0, 1.0, 400)[:, None]
    for n in range(20):
        a = p1[n] + s * (q1[n] - p1[n])
        b = p2[n] + s * (q2[n] - p2[n])
        brute = np.min(np.linalg.norm(a[:, None] - b[None], axis=-1))
        spacing = (np.linalg.norm(q1[n] - p1[n]) + np.linalg.norm(q2[n] - p2[n])) / 399
        assert exact[n] <= brute + 1e-12
        assert brute - exact[n] <= spacing


def test_leg_clearance_against_sampled_points(rng):
    """The clearance of AB, BC, CA against points sampled on the capsules' axes (cylinder
    A1 to A1 + l2 u, piston from there to A4) less the radii."""
    m = _manipulator(platform_radius=0.08, cylinder_length=1.1)  # legs close to each other
    position = _poses(m, rng, 3)
    clearance = leg_clearance(m, position)
    s = np.linspace(0.0, 1.0, 300)[:, None]
    radii = (0.03, 0.015)
    for n in range(3):
        leg = position[n] + m.platform_joint_offsets - m.base_joints
        unit = leg / np.linalg.norm(leg, axis=-1, keepdims=True)
        ends = m.base_joints + 1.1 * unit
        parts = [
            [(m.base_joints[i] + s * (ends[i] - m.base_joints[i]), radii[0]),
             (ends[i] + s * (leg[i] + m.base_joints[i] - ends[i]), radii[1])]
            for i in range(3)
        ]  # fmt: skip
        for k, (i, j) in enumerate(((0, 1), (1, 2), (2, 0))):
            brute = min(
                np.min(np.linalg.norm(a[:, None] - b[None], axis=-1)) - ra - rb
                for a, ra in parts[i]
                for b, rb in parts[j]
            )
            assert clearance[n, k] <= brute + 1e-12
            assert brute - clearance[n, k] < 2.2 / 299
    assert np.all(clearance < 0.2)


def test_buckling_margin_by_hand(paper_manipulator):
    """Euler: P_cr = pi^2 E (pi d^4 / 64) / L^2 at the central pose (L = h / sin beta);
    the margin P_cr / f in compression, infinite in tension and unloaded."""
    m = upu3.Manipulator(structure={"rod_diameter": 0.02, "youngs_modulus": 2.0e11})
    length = m.height / math.sin(m.beta)
    critical = math.pi**2 * 2.0e11 * (math.pi * 0.02**4 / 64) / length**2  # ~ 1.7e4 N
    margin = buckling_margin(m, m.central_position[None], np.array([[100.0, -5.0, 0.0]]))
    assert margin[0, 0] == pytest.approx(critical / 100.0, rel=1e-14)
    assert margin[0, 1] == math.inf and margin[0, 2] == math.inf
    assert upu3.Manipulator(structure={"rod_diameter": 0.02}).structure.youngs_modulus == 2.1e11


def test_absent_sections_change_nothing(paper_manipulator):
    """No structural section: no structure, the same dictionary and file as before."""
    assert paper_manipulator.structure is None
    assert "structure" not in paper_manipulator.to_dict()
    assert "[stiffness]" not in paper_manipulator.to_toml()
    with pytest.raises(upu3.ConfigError, match=r"stiffness\.actuator is not given"):
        stiffness(paper_manipulator, paper_manipulator.central_position, engine="reference")


@pytest.mark.parametrize(
    ("sections", "message"),
    [
        ({"stiffness": {"actuator": -1.0}}, r"stiffness\.actuator = -1\.0: must be > 0"),
        ({"stiffness": {"actuator": [1e6, 2e6]}}, r"expected a number or \[kA, kB, kC\]"),
        ({"collision": {"cylinder_radius": 0.03}}, r"collision\.piston_radius is missing"),
        (
            {"collision": {"cylinder_radius": 0.03, "piston_radius": 0.01, "margin": -1e-3}},
            r"collision\.margin = -0\.001: must be >= 0 m",
        ),
        ({"structure": {"youngs_modulus": 7e10}}, r"structure\.rod_diameter is missing"),
        ({"structure": {"rod_diameter": 20.0e3}}, r"structure\.rod_diameter = 20000\.0: over"),
    ],
)
def test_bad_structural_values_are_refused_in_one_line(sections, message):
    with pytest.raises(upu3.ConfigError, match=message) as error:
        upu3.Manipulator.from_mapping(sections)
    assert "\n" not in str(error.value)


def test_the_structural_sections_read_back_from_their_written_file():
    m = upu3.Manipulator.from_mapping(
        {"stiffness": {"actuator": 2e6}, "collision": {"cylinder_radius": 0.03,
         "piston_radius": 0.015, "margin": 0.005}, "structure": {"rod_diameter": 0.02}}
    )  # fmt: skip
    assert m.structure.actuator_stiffness == (2e6, 2e6, 2e6)
    import tomllib

    assert upu3.Manipulator.from_mapping(tomllib.loads(m.to_toml())) == m


def test_the_stiffness_command(capsys, tmp_path):
    """``upu3 stiffness``: the library's numbers as JSON and text; a file without
    [stiffness] is refused in one line."""
    config = write_file(
        tmp_path, "m.toml",
        "[stiffness]\nactuator = 2.0e6\n[collision]\ncylinder_radius = 0.03\n"
        "piston_radius = 0.015\n[structure]\nrod_diameter = 0.02\n",
    )  # fmt: skip
    argv = ("stiffness", "--at", "0.02,0,0.8", "--config", config, "--engine", "reference")
    status, out, _ = run(capsys, *argv, "--format", "json", "--load", "0,0,500")
    assert status == 0
    document = json.loads(out)
    m = upu3.Manipulator.from_toml(config)
    expected = stiffness(m, [0.02, 0, 0.8], load=[0, 0, 500], engine="reference")
    for key in ("stiffness", "eigenvalues", "eigenvectors", "compliance", "deflection",
                "frequencies_hz", "modes"):  # fmt: skip
        assert np.array_equal(document[key], getattr(expected, key)[0]), key
    assert document["clearance"]["AB"] == expected.clearance[0, 0]
    assert document["buckling_margin"] == {"A": None, "B": None, "C": None}  # in tension
    status, out, _ = run(capsys, *argv)
    assert status == 0 and "natural frequencies (Hz):" in out and "clearance (m): AB" in out
    one_line_error(*run(capsys, "stiffness", "--at", "0.02,0,0.8"))


@pytest.mark.slow  # compiles the structural kernel (about 20 s idle) unless it is cached
@pytest.mark.parametrize("axis", ["vertical", "tangent"])
def test_the_compiled_kernel_gives_the_reference_numbers(axis, rng):
    """The compiled structural kernel (its legs' angular velocity from the geometry, Jacobi
    eigen-pairs) against the NumPy reference (the connectivity matrix, LAPACK), to 1e-12
    of each array's scale, at poses off the symmetric centre (distinct eigenvalues)."""
    m = _manipulator(axis)
    position = _poses(m, rng, 6)
    velocity, acceleration = rng.normal(0, 0.3, (2, 6, 3))
    load = rng.normal(0, 300.0, (6, 3))
    reference = stiffness(m, position, velocity, acceleration, load, engine="reference")
    compiled = stiffness(m, position, velocity, acceleration, load, engine="compiled")
    for name in ("force", "stiffness", "eigenvalues", "eigenvectors", "compliance",
                 "deflection", "mass_matrix", "frequencies_hz", "modes", "clearance",
                 "buckling_margin"):  # fmt: skip
        a, b = getattr(reference, name), getattr(compiled, name)
        scale = np.abs(a[np.isfinite(a)]).max()
        assert np.allclose(a, b, rtol=0, atol=1e-12 * scale), name


def test_the_frequencies_are_those_of_a_free_vibration(rng):
    """The spring-loaded mechanism let go from a small displacement: its equations of
    motion from the independent energy (tests/physics.py: the kinetic energy's Hessian in
    v, the springs' and gravity's potential's Hessian in G by central differences),
    integrated over four periods (DOP853); the period its zero crossings give is upu3's
    frequency to 0.1 %, for each mode."""
    from scipy.integrate import solve_ivp

    m = _manipulator("tangent")
    q0 = _poses(m, rng, 1)[0]
    result = stiffness(m, q0, engine="reference")
    f0 = result.force[0]
    springs = np.array(SPRINGS)

    def lengths(q):
        return np.linalg.norm(q + m.platform_joint_offsets - m.base_joints, axis=-1)

    rest = lengths(q0)

    def potential(q):  # springs: -f0 dL + k dL^2 / 2; gravity from the independent energy
        stretch = lengths(q) - rest
        gravity = mechanical_energy(m, q[None], np.zeros((1, 3)))[0]
        return float(np.sum(-f0 * stretch + 0.5 * springs * stretch**2)) + gravity

    h = 1e-6
    eye = np.eye(3)
    hessian = np.array([[(potential(q0 + h * (a + b)) - potential(q0 + h * (a - b))
                          - potential(q0 - h * (a - b)) + potential(q0 - h * (a + b)))
                         / (4 * h * h) for b in eye] for a in eye])  # fmt: skip
    gradient = [(potential(q0 + h * a) - potential(q0 - h * a)) / (2 * h) for a in eye]
    assert np.max(np.abs(gradient)) < 1e-6 * np.max(np.abs(f0))  # the preload holds it

    def kinetic(v):
        return (
            mechanical_energy(m, q0[None], v[None])[0]
            - mechanical_energy(m, q0[None], np.zeros((1, 3)))[0]
        )

    mass = np.array([[kinetic(a + b) - kinetic(a) - kinetic(b) for b in eye] for a in eye])
    acceleration = -np.linalg.solve(mass, hessian)
    for k in range(3):
        period = 1.0 / result.frequencies_hz[0, k]
        start = np.concatenate([1e-6 * result.modes[0, :, k], np.zeros(3)])
        motion = solve_ivp(
            lambda t, y: np.concatenate([y[3:], acceleration @ y[:3]]),
            (0.0, 4.2 * period), start, method="DOP853", rtol=1e-10, atol=1e-16,
            dense_output=True,
        )  # fmt: skip
        t = np.linspace(0.0, 4.2 * period, 4001)
        along = result.modes[0, :, k] @ motion.sol(t)[:3]
        crossing = np.flatnonzero(np.diff(np.sign(along)) != 0)
        times = t[crossing] - along[crossing] * (t[crossing + 1] - t[crossing]) / (
            along[crossing + 1] - along[crossing]
        )
        measured = (len(times) - 1) / (2 * (times[-1] - times[0]))
        assert measured == pytest.approx(result.frequencies_hz[0, k], rel=1e-3)
