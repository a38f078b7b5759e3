"""No command writes its output onto one of its inputs (issue 18): the same path, a
symbolic link to it, a hard link, standard output redirected into it, a file named
inside an input (a trajectory's table, a sweep's model), a file of an output folder.
Each is refused with one line naming both, and the input is left byte for byte."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import DESIGNER_TOML, one_line_error, run, write_file

import upu3

SRC = str(Path(upu3.__file__).resolve().parents[1])

TRAJECTORY_CSV = "t,x,y,z\n" + "".join(f"{k / 7},0,0,{0.66 + 0.002 * k}\n" for k in range(8))


def _alias(tmp_path: Path, target: str, how: str) -> str:
    """A name for ``target``: itself, a symbolic link to it, or a hard link."""
    if how == "same":
        return target
    alias = tmp_path / f"alias-{how}{Path(target).suffix}"
    if how == "symlink":
        alias.symlink_to(target)
    else:
        os.link(target, alias)
    return str(alias)


def _refused(capsys, argv, files, *words):
    """``upu3 ARGV`` is a one-line error with ``words``; ``files`` are as they were."""
    before = {path: Path(path).read_bytes() for path in files}
    status, out, err = run(capsys, *argv)
    one_line_error(status, out, err)
    assert "is the same file as" in err, err
    for word in words:
        assert word in err, err
    assert {path: Path(path).read_bytes() for path in files} == before
    return err


@pytest.fixture
def _t(tmp_path):
    (tmp_path / "t").mkdir()


@pytest.mark.usefixtures("_t")
@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_solve_output_onto_its_config_or_trajectory(tmp_path, capsys, how):
    config = write_file(tmp_path, "cfg.toml", DESIGNER_TOML)
    trajectory = write_file(tmp_path, "pick.csv", TRAJECTORY_CSV)
    alias = _alias(tmp_path, config, how)
    err = _refused(
        capsys, ["solve", "--config", config, "--trajectory", trajectory, "-o", alias],
        [config, trajectory], f"-o {alias}", f"--config {config}",
    )  # fmt: skip
    assert err.strip() == f"upu3: error: -o {alias} is the same file as --config {config}"
    alias = _alias(tmp_path / "t", trajectory, how) if how != "same" else trajectory
    _refused(
        capsys, ["solve", "--config", config, "--trajectory", trajectory, "-o", alias],
        [config, trajectory], f"-o {alias}", f"--trajectory {trajectory}",
    )  # fmt: skip


@pytest.mark.usefixtures("_t")
@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_every_file_output_refuses_its_inputs(tmp_path, capsys, how):
    """export, report, animate: -o onto --config; animate onto --trajectory."""
    config = write_file(tmp_path, "cfg.toml", DESIGNER_TOML)
    alias = _alias(tmp_path, config, how)
    for argv in (
        ["export", "mjcf", "--config", config, "-o", alias],
        ["report", "--config", config, "-o", alias],
        ["animate", "--config", config, "-o", alias],
    ):
        _refused(capsys, argv, [config], f"-o {alias}", f"--config {config}")
    trajectory = write_file(tmp_path, "t/motion.csv", TRAJECTORY_CSV)
    alias = trajectory if how == "same" else _alias(tmp_path / "t", trajectory, how)
    _refused(
        capsys, ["animate", "--config", config, "--trajectory", trajectory, "-o", alias],
        [trajectory], f"--trajectory {trajectory}",
    )  # fmt: skip


def test_a_file_named_inside_an_input_is_not_replaced(tmp_path, capsys):
    """A trajectory file's table, read by name from inside the TOML: refused where the
    output is written, before anything is replaced."""
    config = write_file(tmp_path, "cfg.toml", DESIGNER_TOML)
    rows = write_file(tmp_path, "rows.csv", TRAJECTORY_CSV)
    trajectory = write_file(
        tmp_path, "pick.toml", '[trajectory]\nkind = "table"\nfile = "rows.csv"\n'
    )
    link = tmp_path / "link.csv"
    link.symlink_to(rows)
    for output in (rows, str(link)):
        for form in ("csv", "json"):
            argv = ["solve", "--config", config, "--trajectory", trajectory, "--format", form]
            _refused(capsys, [*argv, "-o", output], [rows, trajectory], output, "rows.csv")


def test_a_file_of_an_output_folder_is_not_an_input(tmp_path, capsys):
    """plot --out DIR, where --config is DIR/force.png (a hard link too): refused before
    any file of the folder is replaced."""
    folder = tmp_path / "plots"
    folder.mkdir()
    config = write_file(folder, "force.png", DESIGNER_TOML)
    os.link(config, folder / "force.svg")
    before = sorted(os.listdir(folder))
    _refused(
        capsys, ["plot", "--config", config, "--amplitude", "0,0,0.01", "--quantities", "force",
         "--out", str(folder)],
        [config, str(folder / "force.svg")], f"--out {str(folder)!r}", f"--config {config!r}",
    )  # fmt: skip
    assert sorted(os.listdir(folder)) == before  # no staging folder left either
    assert sorted(os.listdir(tmp_path)) == ["plots"]


def test_a_sweeps_model_is_not_its_output(tmp_path, capsys):
    """sweep --out DIR whose spec's model file is DIR/designs.parquet: refused before any
    work (no cluster), naming the model."""
    pytest.importorskip("distributed")
    out = tmp_path / "out"
    out.mkdir()
    model = write_file(out, "designs.parquet", DESIGNER_TOML)
    spec = write_file(
        tmp_path, "spec.toml",
        '[sweep]\nmodel = "out/designs.parquet"\n[sweep.grid]\n"mass.platform" = [3.0, 4.0]\n',
    )  # fmt: skip
    _refused(
        capsys, ["sweep", spec, "--out", str(out), "--overwrite"], [model, spec],
        "designs.parquet", "sweep.model",
    )  # fmt: skip


def _cli(argv, stdin=None, stdout=None):
    return subprocess.run(
        [sys.executable, "-m", "upu3", *argv],
        stdin=stdin, stdout=stdout, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONPATH": SRC}, timeout=300,
    )  # fmt: skip


def test_standard_output_appended_to_an_input(tmp_path):
    """``upu3 config --config cfg.toml >> cfg.toml``, ``simulate --forces f.csv >>
    f.csv``, ``solve --trajectory - < t.csv >> t.csv``: refused, the file unchanged."""
    config = write_file(tmp_path, "cfg.toml", DESIGNER_TOML)
    forces = write_file(tmp_path, "f.csv", "t,f_A,f_B,f_C\n0,1,1,1\n1,1,1,1\n")
    trajectory = write_file(tmp_path, "t.csv", TRAJECTORY_CSV)
    cases = (
        (["config", "--config", config], config, None, f"--config {config}"),
        (["simulate", "--forces", forces], forces, None, f"--forces {forces}"),
        (["solve", "--config", config, "--trajectory", "-"], trajectory, trajectory,
         "--trajectory -"),
    )  # fmt: skip
    for argv, target, source, words in cases:
        before = Path(target).read_bytes()
        with open(target, "a") as sink, open(source or os.devnull) as stdin:
            done = _cli(argv, stdin=stdin, stdout=sink)
        assert done.returncode == 2, done.stderr
        assert done.stderr.strip() == f"upu3: error: standard output is the same file as {words}"
        assert Path(target).read_bytes() == before
