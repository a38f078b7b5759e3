"""A sweep's Pareto objectives (issue 21): ``--objectives`` parsed and checked against
the sweep's metrics, the front of any objectives and senses against a brute-force
dominance check, and the printed front and the figure of ``upu3 sweep`` on them."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.analysis.sweep import parse_sweep_spec
from upu3.analysis.sweep_designs import pareto_designs, parse_objectives

STIFFNESS_SWEEP = (
    '[sweep]\ntrajectory = "combined"\nsamples = 5\n'
    '[sweep.grid]\n"stiffness.actuator" = [1.0e6, 2.0e6, 4.0e6, 8.0e6]\n'
)


def _brute_front(values: np.ndarray, larger: list[bool]) -> list[int]:
    """The rows no other row beats on every column (larger or smaller the better), NaN
    rows out, by the definition of dominance."""
    signed = values * np.where(larger, -1.0, 1.0)
    rows = [i for i in range(len(signed)) if np.all(np.isfinite(signed[i]))]
    return [
        i for i in rows
        if not any(np.all(signed[j] <= signed[i]) and np.any(signed[j] < signed[i]) for j in rows)
    ]  # fmt: skip


def test_objectives_take_the_metrics_sense_or_the_one_given():
    metrics = parse_sweep_spec(
        {"sweep": {"trajectory": "combined", "grid": {"stiffness.actuator": [1e6, 2e6]}}}
    ).metrics
    assert parse_objectives("peak_force,min_stiffness", metrics) == (
        ("peak_force", False),
        ("min_stiffness", True),
    )
    assert parse_objectives(" peak_power:max , lowest_frequency:min,rms_force", metrics) == (
        ("peak_power", True),
        ("lowest_frequency", False),
        ("rms_force", False),
    )


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("peak_force", "two or more"),
        ("peak_force,peak_force", "'peak_force' is given twice"),
        ("peak_force,stiffness", "'stiffness' is not a metric of this sweep; the metrics: "),
        ("peak_force,min_clearance", "its section is not in the sweep's model"),
        ("peak_force,error", "'error' is not a metric"),
        ("peak_force:least,worst_condition", "the sense is min or max, not 'least'"),
    ],
)
def test_bad_objectives_are_refused_naming_them(text, words):
    grid = {"geometry.height": [0.8, 0.9]}
    metrics = parse_sweep_spec({"sweep": {"trajectory": "combined", "grid": grid}}).metrics
    with pytest.raises(upu3.Upu3Error, match=words.replace("(", r"\(")):
        parse_objectives(text, metrics)


@pytest.mark.parametrize("count", [2, 3])
def test_the_front_of_any_senses_is_the_brute_force_one(count):
    """Random metrics with ties, repeated rows and NaN: the front (the O(D log D) sweep for
    two objectives, the pairwise check for more) is the set of rows nothing dominates."""
    rng = np.random.default_rng(11 + count)
    values = rng.integers(0, 6, (60, count)).astype(float)  # many ties and repeats
    values[[4, 9]] = np.nan
    names = [f"m{k}" for k in range(count)]
    for larger in ([False] * count, [True] + [False] * (count - 1), [True] * count):
        front = pareto_designs(dict(zip(names, values.T, strict=True)), names, larger=larger)
        assert sorted(front.tolist()) == _brute_front(values, larger)
        first = values[front, 0] * (-1.0 if larger[0] else 1.0)
        assert np.all(np.diff(first) >= 0)  # by the first objective, best first


def test_a_sense_for_each_objective():
    with pytest.raises(upu3.Upu3Error, match="one sense for each of the 2 objectives"):
        pareto_designs({"a": [1.0], "b": [2.0]}, ["a", "b"], larger=[True])


def _frame(spec):
    """Rows of the stiffness sweep as the command gets them (made up, so that the front is
    known): design 1 is beaten on force and stiffness by design 2; design 3 errs."""
    pandas = pytest.importorskip("pandas")
    data = {
        "design": [0, 1, 2, 3],
        "stiffness.actuator": [1.0e6, 2.0e6, 4.0e6, 8.0e6],
        "reachable": [True, True, True, False],
        "error": ["", "", "", "leg B cannot reach it"],
        "peak_force": [100.0, 130.0, 120.0, np.nan],
        "peak_force_A": [100.0, 130.0, 120.0, np.nan],
        "peak_force_B": [90.0, 110.0, 100.0, np.nan],
        "peak_force_C": [80.0, 100.0, 90.0, np.nan],
        "rms_force": [50.0, 60.0, 55.0, np.nan],
        "peak_power": [10.0, 12.0, 11.0, np.nan],
        "stroke_min": [0.1] * 3 + [np.nan],
        "stroke_max": [0.3] * 3 + [np.nan],
        "worst_condition": [5.0, 1.0, 9.0, np.nan],
        "peak_holding_moment": [1.0] * 3 + [np.nan],
        "limit_samples": [0, 0, 0, 0],
        "min_stiffness": [1.0e5, 1.5e5, 3.0e5, np.nan],
        "lowest_frequency": [20.0, 28.0, 40.0, np.nan],
    }
    assert set(data) == {"design", *spec.keys, *spec.metrics}
    return pandas.DataFrame(data)


def test_the_command_prints_and_draws_the_front_of_its_objectives(tmp_path, capsys, monkeypatch):
    """upu3 sweep --objectives peak_force,min_stiffness: the front is designs 0 and 2
    (the made-up rows' dominance), its table shows min_stiffness; the default objectives
    give another front (designs 0 and 1, by force and condition)."""
    pytest.importorskip("distributed")
    pytest.importorskip("pyarrow")
    from upu3.analysis import sweep_run
    from upu3.analysis.sweep import read_sweep_spec

    path = tmp_path / "spec.toml"
    path.write_text(STIFFNESS_SWEEP)
    frame = _frame(read_sweep_spec(path))

    def run_sweep(spec, *, out, **options):
        Path(out).mkdir()  # as the sweep makes its folder
        return frame

    monkeypatch.setattr(sweep_run, "run_sweep", run_sweep)
    drawn = []
    from upu3.app import sweep_summary

    original = sweep_summary.pareto_designs
    monkeypatch.setattr(
        sweep_summary,
        "pareto_designs",
        lambda rows, names, **options: (
            drawn.append(list(names)) or original(rows, names, **options)
        ),
    )
    out = tmp_path / "out"
    argv = ("sweep", str(path), "--out", str(out), "--no-progress")
    status, text, err = run(capsys, *argv, "--objectives", "peak_force,min_stiffness")
    assert status == 0, err
    assert "Pareto front of (peak_force min, min_stiffness max): 2 design(s)" in text
    table = text.split("Pareto front of")[1].splitlines()
    assert "min_stiffness [N/m]" in table[1]
    assert [int(line.split()[0]) for line in table[2:4]] == [0, 2]
    assert sorted(os.listdir(out)) == ["pareto.png", "pareto.svg"]
    assert drawn == [["peak_force", "min_stiffness"]] * 2  # the text's front and the figure's
    default = sweep_summary.summary_text(frame, read_sweep_spec(path))
    assert "Pareto front of (peak_force min, worst_condition min): 2 design(s)" in default
    table = default.split("Pareto front of")[1].splitlines()
    assert [int(line.split()[0]) for line in table[2:4]] == [0, 1]


def test_objectives_the_sweep_lacks_are_a_usage_error_before_it_runs(tmp_path, capsys):
    path = tmp_path / "spec.toml"
    path.write_text(
        '[sweep]\ntrajectory = "combined"\nsamples = 5\n[sweep.grid]\n"geometry.height" = [0.8]\n'
    )
    out = tmp_path / "out"
    status, text, err = run(
        capsys, "sweep", str(path), "--out", str(out), "--objectives", "peak_force,min_stiffness"
    )
    one_line_error(status, text, err)
    assert "--objectives 'peak_force,min_stiffness': 'min_stiffness' is not a metric" in err
    assert not out.exists()
