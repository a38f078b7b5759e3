"""The structural quantities along a motion, over the workspace and a sweep, and the
clearance and buckling limits: each against upu3.stiffness (checked against physics in
test_structure.py) at the samples, or against a brute-force count."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from conftest import one_line_error, run, write_file
from test_structure import STRUCTURE, _manipulator

import upu3
from upu3.analysis.clearance import leg_clearance
from upu3.analysis.structure import stiffness
from upu3.analysis.structure_motion import check_structure_limits, structure_summary
from upu3.analysis.workspace_metric import with_metric

STRUCTURAL_FILE = (
    "[stiffness]\nactuator = [2.0e6, 3.0e6, 2.5e6]\n[collision]\ncylinder_radius = 0.03\n"
    "piston_radius = 0.015\n{margin}[structure]\nrod_diameter = 0.02\n"
)


def test_solve_gives_the_structural_columns_of_its_motion(capsys, tmp_path):
    """``upu3 solve`` with the sections: k_min, deflection, f1_hz, clearances and margins
    are those of upu3.stiffness at the motion's samples (its forces preloading K)."""
    config = write_file(tmp_path, "m.toml", STRUCTURAL_FILE.format(margin=""))
    names = ["k_min", "deflection_x", "deflection_y", "deflection_z", "f1_hz"]
    names += ["clearance_AB", "clearance_BC", "clearance_CA", "buckling_A", "buckling_B"]
    argv = ["solve", "--case", "horizontal", "--samples", "3", "--config", config]
    status, out, _ = run(capsys, *argv, "--engine", "reference", "--format", "json")
    assert status == 0
    document = json.loads(out)
    table = document["columns"]
    m = upu3.Manipulator.from_toml(config)
    samples = upu3.paper_motion("horizontal", m).evaluate(np.array([0.0, 1.5, 3.0]))
    expected = stiffness(
        m, samples.position, samples.velocity, samples.acceleration, engine="reference"
    )
    assert np.allclose(table["k_min"], expected.k_min, rtol=1e-12)
    assert np.allclose(table["f1_hz"], expected.lowest_frequency, rtol=1e-12)
    assert np.allclose(table["deflection_y"], expected.deflection[:, 1], rtol=1e-10)
    assert np.allclose(table["clearance_CA"], expected.clearance[:, 2], rtol=1e-12)
    assert table["buckling_A"] == [None, None, None]  # in tension: infinite, null in JSON
    status, out, _ = run(capsys, *argv, "--columns", ",".join(names))
    assert status == 0 and out.splitlines()[0] == ",".join(names)
    status, out, _ = run(capsys, "solve", "--samples", "3")  # no section: no such column
    assert "k_min" not in out.splitlines()[0]
    one_line_error(*run(capsys, "solve", "--samples", "3", "--columns", "t,k_min"))


def test_a_clearance_below_the_margin_is_a_limit(capsys, tmp_path):
    """collision.margin beyond the legs' clearance: a LimitError naming the legs, time and
    value; --allow-limits warns and writes the rows."""
    config = write_file(tmp_path, "m.toml", STRUCTURAL_FILE.format(margin="margin = 0.2\n"))
    argv = ["solve", "--case", "vertical", "--samples", "5", "--config", config]
    status, out, err = run(capsys, *argv, "--engine", "reference")
    assert status != 0 and out == ""
    assert re.search(r"legs [ABC] and [ABC] at t = [\d.]+ s.*clearance 0\.1\d+ m is below", err)
    status, out, err = run(capsys, *argv, "--engine", "reference", "--allow-limits")
    assert status == 0 and len(out.splitlines()) == 6 and "structural limits (allowed)" in err


def test_a_buckling_margin_below_one_is_a_limit():
    m = upu3.Manipulator(structure={"rod_diameter": 0.02})
    columns = {"buckling_A": np.array([3.0, 2.0]), "buckling_B": np.array([np.inf, 0.5])}
    columns["buckling_C"] = np.array([np.inf, np.inf])
    with pytest.raises(upu3.LimitError, match=r"leg B at t = 0\.5 s .*margin 0\.5 is below 1"):
        check_structure_limits(m, columns, np.array([0.0, 0.5]))
    with pytest.warns(upu3.LimitWarning, match="1 sample"):
        check_structure_limits(m, columns, np.array([0.0, 0.5]), allow_limits=True)


def test_size_gives_the_structural_extremes_of_the_motion(capsys, tmp_path):
    """``upu3 size``: min_stiffness, max_deflection, lowest_frequency and min_clearance
    (with its pair and time) are the extremes of upu3.stiffness over the samples."""
    config = write_file(tmp_path, "m.toml", STRUCTURAL_FILE.format(margin=""))
    argv = ["size", "--case", "combined", "--samples", "7", "--config", config]
    status, out, _ = run(capsys, *argv, "--format", "json")
    assert status == 0
    document = json.loads(out)
    m = upu3.Manipulator.from_toml(config)
    times = np.linspace(0.0, 3.0, 7)
    samples = upu3.paper_motion("combined", m).evaluate(times)
    expected = stiffness(
        m, samples.position, samples.velocity, samples.acceleration, engine="reference"
    )
    assert document["min_stiffness"]["value"] == pytest.approx(expected.k_min.min(), rel=1e-12)
    assert document["min_stiffness"]["time"] == times[np.argmin(expected.k_min)]
    size = np.linalg.norm(expected.deflection, axis=-1)
    assert document["max_deflection"]["value"] == pytest.approx(size.max(), rel=1e-10)
    f1 = expected.lowest_frequency
    assert document["lowest_frequency"]["value"] == pytest.approx(f1.min(), rel=1e-12)
    index, pair = np.unravel_index(np.argmin(expected.clearance), (7, 3))
    assert document["min_clearance"]["pair"] == ("AB", "BC", "CA")[pair]
    assert document["min_clearance"]["time"] == times[index]
    assert document["min_buckling_margin"] == {"value": None, "leg": None}  # all in tension
    status, out, _ = run(capsys, *argv)
    assert status == 0 and re.search(r"(?m)^min_clearance: 0\.1\d+ m \(legs \w\w\) at t = ", out)
    columns = {"buckling_A": np.array([3.0, 2.0]), "buckling_B": np.array([np.inf, 1.5])}
    columns["buckling_C"] = np.array([np.inf, np.inf])
    summary = structure_summary(
        upu3.Manipulator(structure={"rod_diameter": 0.02}), columns, np.array([0.0, 0.5])
    )
    assert summary == {"min_buckling_margin": {"value": 1.5, "leg": "B", "time": 0.5}}


def test_the_workspace_by_a_structural_metric(capsys, tmp_path):
    """``--metric stiffness``: each reachable cell holds k_min of upu3.stiffness there; the
    JSON's minimum is the map's, and where. With a collision margin, exactly the cells
    whose clearance is below it leave the workspace."""
    config = write_file(tmp_path, "m.toml", STRUCTURAL_FILE.format(margin="margin = 0.1\n"))
    m = upu3.Manipulator.from_toml(config)
    plain = upu3.workspace(m, 6)
    space = with_metric(m, plain, "stiffness")
    points = plain.points()
    clearance = leg_clearance(m, points).min(-1)
    assert space.reachable_count == np.count_nonzero(clearance >= 0.1) < plain.reachable_count
    kept = points[clearance >= 0.1]
    expected = stiffness(m, kept, engine="reference").k_min
    assert np.allclose(space.values[space.reachable], expected, rtol=1e-12)
    status, out, _ = run(capsys, "workspace", "--config", config, "--resolution", "6",
                         "--metric", "stiffness", "--format", "json")  # fmt: skip
    document = json.loads(out)
    assert document["metric_min"] == pytest.approx(expected.min(), rel=1e-12)
    assert document["metric_min_at"] == pytest.approx(kept[np.argmin(expected)].tolist())
    one_line_error(*run(capsys, "workspace", "--resolution", "6", "--metric", "clearance"))


def test_a_sweep_with_the_sections_has_the_structural_metrics(tmp_path):
    """Each design's min_stiffness, lowest_frequency and min_clearance are upu3 size's
    extremes of that design (its manipulator, its motion); a sweep without the sections
    keeps its columns."""
    from upu3.analysis.sweep import METRICS, parse_sweep_spec
    from upu3.analysis.sweep_designs import design_table
    from upu3.analysis.sweep_eval import evaluate_designs

    sweep = {"trajectory": "combined", "samples": 5, "grid": {"geometry.height": [0.8, 0.9]}}
    structural = {"stiffness": {"actuator": 2.0e6},
                  "collision": {"cylinder_radius": 0.03, "piston_radius": 0.015}}  # fmt: skip
    assert parse_sweep_spec({"sweep": sweep}, "spec.toml").metrics == METRICS
    write_file(tmp_path, "m.toml", upu3.Manipulator.from_mapping(structural).to_toml())
    spec = parse_sweep_spec({"sweep": {**sweep, "model": "m.toml"}}, "spec.toml", tmp_path)
    assert list(spec.metrics) == [*METRICS, "min_stiffness", "lowest_frequency", "min_clearance"]
    table = design_table(spec)
    columns = {key: list(table[key]) for key in spec.keys}
    rows = evaluate_designs(spec, [0, 1], columns)
    assert rows["reachable"] == [True, True]
    for d, height in enumerate((0.8, 0.9)):
        m = upu3.Manipulator.from_mapping({"geometry": {"height": height}, **structural})
        samples = spec.motion(m).evaluate(spec.times())
        expected = stiffness(
            m, samples.position, samples.velocity, samples.acceleration, engine="reference"
        )
        assert rows["min_stiffness"][d] == pytest.approx(expected.k_min.min(), rel=1e-9)
        assert rows["lowest_frequency"][d] == pytest.approx(expected.lowest_frequency.min())
        assert rows["min_clearance"][d] == pytest.approx(expected.clearance.min(), rel=1e-12)


def test_the_report_shows_stiffness_and_frequency_against_time():
    """With [stiffness] the report's panels gain k_min and f1_hz over the run's samples
    (upu3.stiffness's numbers) and its page the structural extremes."""
    from upu3.analysis.report_run import solve_for_report
    from upu3.app.report import panels
    from upu3.app.report_content import report_page

    m = _manipulator()
    times = np.linspace(0.0, 3.0, 4)
    motion = upu3.paper_motion("horizontal", m)
    run_, _ = solve_for_report(m, motion, times, "horizontal")
    shown = {curve[0]: curve[2] for panel in panels(run_) for curve in panel.curves}
    samples = motion.evaluate(times)
    expected = stiffness(
        m, samples.position, samples.velocity, samples.acceleration, engine="reference"
    )
    assert np.allclose(shown["k_min"], expected.k_min, rtol=1e-12)
    assert np.allclose(shown["f1_hz"], expected.lowest_frequency, rtol=1e-12)
    page = report_page(run_, "", "report")
    assert re.search(r"min_clearance: 0\.\d+ m \(legs \w\w\) at t = ", page)
    plain, _ = solve_for_report(upu3.Manipulator(), motion, times, "horizontal")
    assert len(panels(plain)) == len(panels(run_)) - 2
    assert "Structure" not in report_page(plain, "", "report")


def test_the_pareto_front_of_structural_objectives():
    """Smaller force and larger stiffness both better: the front against a brute-force
    dominance check, ordered by the first objective; the two-metric front of force and
    condition is pareto_front's."""
    from upu3.analysis.sweep_designs import pareto_designs, pareto_front

    rng = np.random.default_rng(5)
    force, k_min, condition = rng.uniform(1.0, 2.0, (3, 40))
    force[3] = np.nan
    rows = {"peak_force": force, "min_stiffness": k_min, "worst_condition": condition}
    front = pareto_designs(rows, ["peak_force", "min_stiffness"])
    brute = [
        i for i in range(40) if np.isfinite(force[i]) and not any(
            force[j] <= force[i] and k_min[j] >= k_min[i]
            and (force[j] < force[i] or k_min[j] > k_min[i])
            for j in range(40) if np.isfinite(force[j])
        )
    ]  # fmt: skip
    assert sorted(front.tolist()) == brute and np.all(np.diff(force[front]) > 0)
    assert np.all(np.diff(k_min[front]) > 0)  # along the front: more force buys stiffness
    both = pareto_designs(rows, ["peak_force", "worst_condition"])
    assert both.tolist() == pareto_front(force, condition).tolist()


def test_a_sweep_of_the_actuators_stiffness():
    """Swept stiffness.actuator: four times the springs, twice the frequency (to the
    preload's small geometric term) and four times k_min."""
    from upu3.analysis.sweep import parse_sweep_spec
    from upu3.analysis.sweep_designs import design_table
    from upu3.analysis.sweep_eval import evaluate_designs

    grid = {"stiffness.actuator": [1.0e6, 4.0e6]}
    spec = parse_sweep_spec({"sweep": {"trajectory": "combined", "samples": 5, "grid": grid}})
    table = design_table(spec)
    rows = evaluate_designs(spec, [0, 1], {key: list(table[key]) for key in spec.keys})
    low, high = rows["lowest_frequency"]
    assert high / low == pytest.approx(2.0, rel=1e-3)
    assert rows["min_stiffness"][1] / rows["min_stiffness"][0] == pytest.approx(4.0, rel=1e-3)


def test_the_report_holds_the_structural_limits():
    """A report of a motion whose legs come closer than collision.margin is refused as
    solve refuses it; allowed, the warning is among the report's."""
    from upu3.analysis.report_run import solve_for_report

    m = upu3.Manipulator(structure={**STRUCTURE, "collision_margin": 0.2})
    motion = upu3.paper_motion("vertical", m)
    times = np.linspace(0.0, 3.0, 4)
    with pytest.raises(upu3.LimitError, match=r"legs [ABC] and [ABC] at t = "):
        solve_for_report(m, motion, times, "vertical")
    run_, _ = solve_for_report(m, motion, times, "vertical", allow_limits=True)
    assert any("structural limits (allowed)" in text for text in run_.warnings)
