"""Files and streams: outputs never destroy what sat at the path, honour the umask, are
valid CSV and reproducible; signals clean up; stdout and stderr are kept apart."""

from __future__ import annotations

import contextlib
import csv
import errno
import io
import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from conftest import run

import upu3
import upu3.io.output
from upu3.app.cli import main
from upu3.io.output import open_output

PYTHON = sys.executable


@contextlib.contextmanager
def umask(mask: int):
    old = os.umask(mask)
    try:
        yield
    finally:
        os.umask(old)


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def mjcf_text() -> str:
    from upu3.io.mjcf import mjcf

    return mjcf(upu3.Manipulator.paper())


# --- 1. what sits at the path survives -------------------------------------------------


def test_export_through_a_symlink_writes_its_target_and_keeps_the_link(tmp_path, capsys):
    target = tmp_path / "target.xml"
    target.write_text("old")
    target.chmod(0o640)
    link = tmp_path / "link.xml"
    link.symlink_to("target.xml")
    status, _, err = run(capsys, "export", "mjcf", "-o", str(link))
    assert status == 0, err
    assert link.is_symlink() and os.readlink(link) == "target.xml"
    assert target.read_text() == mjcf_text()
    assert mode(target) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.xml", "target.xml"]


def test_export_through_a_dangling_symlink_creates_its_target(tmp_path, capsys):
    link = tmp_path / "link.xml"
    link.symlink_to("new.xml")
    assert run(capsys, "export", "mjcf", "-o", str(link))[0] == 0
    assert link.is_symlink() and (tmp_path / "new.xml").read_text() == mjcf_text()


def test_export_into_a_fifo_writes_to_its_reader(tmp_path, capsys):
    fifo = tmp_path / "pipe.xml"
    os.mkfifo(fifo)
    received = []

    def reader():
        with open(fifo, "rb") as stream:
            received.append(stream.read())

    thread = threading.Thread(target=reader, daemon=True)
    thread.start()
    status, _, err = run(capsys, "export", "mjcf", "-o", str(fifo))
    thread.join(timeout=30)
    assert not thread.is_alive()
    assert status == 0, err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)  # still a FIFO, not a regular file
    assert received == [mjcf_text().encode()]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe.xml"]


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="mknod needs root")
def test_export_onto_a_character_device_writes_it_and_keeps_it(tmp_path, capsys):
    device = tmp_path / "null"  # a /dev/null made inside the temporary folder
    try:
        os.mknod(device, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("no CAP_MKNOD here")
    status, _, err = run(capsys, "export", "mjcf", "-o", str(device))
    assert status == 0, err
    info = os.lstat(device)
    assert stat.S_ISCHR(info.st_mode) and info.st_rdev == os.makedev(1, 3)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["null"]


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="mknod needs root")
def test_a_full_device_names_the_users_path(tmp_path, capsys):
    device = tmp_path / "full"  # a /dev/full made inside the temporary folder
    try:
        os.mknod(device, 0o666 | stat.S_IFCHR, os.makedev(1, 7))
    except PermissionError:
        pytest.skip("no CAP_MKNOD here")
    status, _, err = run(capsys, "export", "mjcf", "-o", str(device))
    assert status == 2
    assert err == f"upu3: error: -o {str(device)!r}: cannot write (No space left on device)\n"
    assert stat.S_ISCHR(os.lstat(device).st_mode)


def test_a_link_to_a_pipe_like_dev_stdout_writes_the_pipe(tmp_path):
    # /dev/stdout -> /proc/self/fd/1 -> "pipe:[...]", which is no path to write beside.
    link = tmp_path / "stdout"
    link.symlink_to("/proc/self/fd/1")
    done = subprocess.run(
        ["bash", "-c", f"{PYTHON} -m upu3 export mjcf -o {link} | cat"],
        capture_output=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.decode() == mjcf_text()
    assert link.is_symlink() and sorted(p.name for p in tmp_path.iterdir()) == ["stdout"]


def test_a_hard_linked_file_is_written_in_place(tmp_path, capsys):
    first = tmp_path / "model.xml"
    first.write_text("old")
    second = tmp_path / "also.xml"
    os.link(first, second)
    assert run(capsys, "export", "mjcf", "-o", str(first))[0] == 0
    assert os.path.samefile(first, second)
    assert second.read_text() == mjcf_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["also.xml", "model.xml"]


def test_export_dash_writes_stdout(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, out, err = run(capsys, "export", "mjcf", "-o", "-")
    assert (status, err) == (0, "")
    assert out == mjcf_text()
    assert list(tmp_path.iterdir()) == []  # no file named "-"


def test_binary_output_to_dash_goes_to_stdout_bytes(monkeypatch):
    sink = io.BytesIO()
    text = io.TextIOWrapper(sink, encoding="utf-8")
    monkeypatch.setattr(sys, "stdout", text)
    with open_output("-", "wb") as stream:
        stream.write(b"\x89PNG")
    assert sink.getvalue() == b"\x89PNG"


# --- 2. modes follow the umask ---------------------------------------------------------


@pytest.mark.parametrize(("mask", "expected"), [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_a_new_file_honours_the_umask(tmp_path, capsys, mask, expected):
    path = tmp_path / "model.xml"
    with umask(mask):
        assert run(capsys, "export", "mjcf", "-o", str(path))[0] == 0
    assert mode(path) == expected


def test_a_replaced_file_keeps_its_mode(tmp_path, capsys):
    path = tmp_path / "model.xml"
    path.write_text("old")
    path.chmod(0o604)  # neither the umask's 0644 nor a temporary file's 0600
    with umask(0o022):
        assert run(capsys, "export", "mjcf", "-o", str(path))[0] == 0
    assert mode(path) == 0o604 and path.read_text() == mjcf_text()


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """One ``reproduce`` run under umask 027 (neither 022's modes nor mkstemp's 0600)."""
    folder = tmp_path_factory.mktemp("reproduce") / "results"
    with umask(0o027):
        status = main(["reproduce", "--out", str(folder), "--samples", "31"])
    assert status == 0
    return folder


def test_reproduce_honours_the_umask(reproduced):
    assert mode(reproduced) == 0o750
    files = list(reproduced.iterdir())
    assert len(files) == 19
    assert {p.name: mode(p) for p in files} == {p.name: 0o640 for p in files}


def one_example(monkeypatch):
    """Only the paper's first example: half the work, the same writing."""
    import upu3.app.reproduce

    monkeypatch.setattr(upu3.app.reproduce, "EXAMPLES", upu3.app.reproduce.EXAMPLES[:1])


def test_reproduce_into_an_existing_folder_keeps_links_and_modes(tmp_path, capsys, monkeypatch):
    out = tmp_path / "results"
    out.mkdir()
    elsewhere = tmp_path / "kept_summary.csv"
    elsewhere.write_text("old")
    (out / "summary.csv").symlink_to(elsewhere)
    (out / "vertical.csv").write_text("old")
    (out / "vertical.csv").chmod(0o604)
    one_example(monkeypatch)
    with umask(0o022):
        status, _, err = run(capsys, "reproduce", "--out", str(out), "--samples", "11")
    assert status == 0, err
    assert (out / "summary.csv").is_symlink()
    assert elsewhere.read_text().startswith("example,actuator,")
    assert mode(out / "vertical.csv") == 0o604
    assert mode(out / "fig2_vertical_force.png") == 0o644
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept_summary.csv", "results"]


# --- 3. every CSV is valid CSV ---------------------------------------------------------


def _parse_constant_width(text: str) -> list[list[str]]:
    rows = list(csv.reader(io.StringIO(text, newline="")))
    assert len(rows) >= 2
    widths = {len(row) for row in rows}
    assert widths == {len(rows[0])}, widths
    return rows


def test_every_csv_of_reproduce_parses_with_a_constant_field_count(reproduced):
    tables = sorted(reproduced.glob("*.csv"))
    assert [p.name for p in tables] == [
        "horizontal.csv",
        "summary.csv",
        "tangent_horizontal.csv",
        "tangent_vertical.csv",
        "vertical.csv",
    ]
    for path in tables:
        _parse_constant_width(path.read_text())
    rows = _parse_constant_width((reproduced / "summary.csv").read_text())
    assert rows[0] == [
        "example",
        "actuator",
        "peak_force_N",
        "peak_power_W",
        "work_J",
        "peak_yaw_moment_Nm",
        "stroke_margin_low_m",
        "stroke_margin_high_m",
    ]
    assert {row[0] for row in rows[1:]} == {
        "vertical, vertical axes (given)",
        "vertical, tangent axes",
        "horizontal, vertical axes (given)",
        "horizontal, tangent axes",
    }
    for row in rows[1:]:
        assert all(float(cell) >= 0 for cell in row[2:4])


def test_solve_and_simulate_csv_parse_with_a_constant_field_count(tmp_path, capsys):
    status, out, err = run(capsys, "solve", "--samples", "11")
    assert status == 0, err
    rows = _parse_constant_width(out)
    forces = tmp_path / "forces.csv"
    columns = [rows[0].index(name) for name in ("t", "f_A", "f_B", "f_C")]
    forces.write_text("\n".join(",".join(row[k] for k in columns) for row in rows) + "\n")
    status, out, err = run(capsys, "simulate", "--forces", str(forces))
    assert status == 0, err
    _parse_constant_width(out)


# --- 5. errors name the user's path ----------------------------------------------------


def test_an_unwritable_path_is_named_as_given(capsys):
    status, out, err = run(capsys, "export", "mjcf", "-o", "/proc/m.xml")
    assert status == 2 and out == ""
    assert err.startswith("upu3: error: -o '/proc/m.xml': cannot write (")
    assert err.count("\n") == 1 and ".tmp" not in err


def _full_disk(monkeypatch):
    """Every file opened through ``os.fdopen`` by upu3.io.output fails to write: ENOSPC."""
    real_fdopen = os.fdopen

    class Full(io.RawIOBase):
        def __init__(self, fd, mode):
            self.inner = real_fdopen(fd, "wb", buffering=0)
            self.name = self.inner.name

        def writable(self):
            return True

        def write(self, data):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        def close(self):
            self.inner.close()
            super().close()

    def fdopen(fd, mode="r", *args, encoding=None, **kwargs):
        raw = io.BufferedWriter(Full(fd, mode))
        return raw if "b" in mode else io.TextIOWrapper(raw, encoding=encoding)

    monkeypatch.setattr(upu3.io.output.os, "fdopen", fdopen)


def test_a_full_disk_names_the_users_path_and_keeps_the_old_file(tmp_path, capsys, monkeypatch):
    path = tmp_path / "model.xml"
    path.write_text("old")
    _full_disk(monkeypatch)
    status, _, err = run(capsys, "export", "mjcf", "-o", str(path))
    assert status == 2
    assert err == f"upu3: error: -o {str(path)!r}: cannot write (No space left on device)\n"
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.xml"]


def test_a_full_disk_during_reproduce_names_the_folder(tmp_path, capsys, monkeypatch):
    out = tmp_path / "results"
    one_example(monkeypatch)
    _full_disk(monkeypatch)
    status, _, err = run(capsys, "reproduce", "--out", str(out), "--samples", "11")
    assert status == 2
    assert err == f"upu3: error: --out {str(out)!r}: cannot write (No space left on device)\n"
    assert list(tmp_path.iterdir()) == []  # no folder, no staging


# --- 6. reproducible figures -----------------------------------------------------------


def test_reproduce_twice_gives_the_same_bytes(reproduced, tmp_path):
    again = tmp_path / "again"
    with umask(0o027):
        assert main(["reproduce", "--out", str(again), "--samples", "31"]) == 0
    names = sorted(p.name for p in reproduced.iterdir())
    assert names == sorted(p.name for p in again.iterdir())
    assert any(name.endswith(".svg") for name in names)
    assert any(name.endswith(".png") for name in names)
    different = [n for n in names if (reproduced / n).read_bytes() != (again / n).read_bytes()]
    assert different == []
    assert b"<dc:date>" not in (reproduced / "fig2_vertical_force.svg").read_bytes()


# --- 4. signals ------------------------------------------------------------------------


def test_sigterm_and_sighup_during_reproduce_clean_up(tmp_path):
    """Two runs at once (one per signal): each signalled once its staging folder holds
    figures; each ends with its status and one line, leaving no staging and no folder."""
    runs = {}
    for signum, status, line in (
        (signal.SIGTERM, 143, "upu3: terminated"),
        (signal.SIGHUP, 129, "upu3: hangup"),
    ):
        folder = tmp_path / signum.name
        folder.mkdir()
        process = subprocess.Popen(
            [PYTHON, "-m", "upu3", "reproduce", "--out", "results", "--samples", "11"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            cwd=folder,
        )
        runs[signum] = (folder, process, status, line)
    try:
        deadline = time.monotonic() + 300
        waiting = dict(runs)
        while waiting:
            for signum, (folder, process, _, _) in list(waiting.items()):
                assert process.poll() is None, process.communicate()
                staging = [p for p in folder.iterdir() if p.name.startswith(".results.staging.")]
                if staging and any(staging[0].iterdir()):
                    process.send_signal(signum)
                    del waiting[signum]
            assert time.monotonic() < deadline, "no staging folder appeared"
            time.sleep(0.01)
        for folder, process, status, line in runs.values():
            stdout, stderr = process.communicate(timeout=120)
            assert process.returncode == status, stderr
            assert stderr.decode() == line + "\n"
            assert stdout == b""
            assert list(folder.iterdir()) == []  # no staging folder, no results folder
    finally:
        for _, process, _, _ in runs.values():
            if process.poll() is None:
                process.kill()
                process.wait()


# --- 7. stdout and stderr kept apart ----------------------------------------------------


def _shell(command: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", "-c", command], capture_output=True, timeout=120, env=dict(os.environ)
    )


UPU3 = f"{PYTHON!s} -m upu3"


def test_with_stderr_closed_warnings_do_not_go_into_stdout():
    done = _shell(f"{UPU3} solve --samples 3 --condition-limit 1 2>&-")
    assert done.returncode == 0
    assert b"warning" not in done.stdout
    rows = _parse_constant_width(done.stdout.decode())
    assert rows[0][0] == "t" and len(rows) == 4


def test_with_stderr_closed_errors_do_not_go_into_stdout():
    done = _shell(f"{UPU3} --verbose solve --amplitude 0,0,2 2>&-")
    assert (done.returncode, done.stdout) == (2, b"")


def test_with_stdout_closed_one_line_and_status_2():
    done = _shell(f"{UPU3} solve --samples 3 >&-")
    assert done.returncode == 2
    assert done.stderr == b"upu3: error: cannot write to standard output (closed)\n"


def test_with_stdout_closed_a_file_output_still_works(tmp_path):
    path = tmp_path / "m.xml"
    done = _shell(f"{UPU3} export mjcf -o {path} >&-")
    assert done.returncode == 0, done.stderr
    assert path.read_text() == mjcf_text()


def test_a_full_stdout_is_one_line(tmp_path):
    path = tmp_path / "full"
    if os.geteuid() != 0:
        pytest.skip("mknod needs root")
    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 7))
    except PermissionError:
        pytest.skip("no CAP_MKNOD here")
    done = _shell(f"{UPU3} solve --samples 3 > {path}")
    assert done.returncode == 2
    assert (
        done.stderr == b"upu3: error: cannot write to standard output (No space left on device)\n"
    )


def test_a_broken_pipe_exits_quietly_with_141():
    done = _shell(f"{UPU3} solve --samples 5000 | head -1; exit ${{PIPESTATUS[0]}}")
    assert done.returncode == 141
    assert done.stderr == b""
    assert done.stdout.startswith(b"t,x,y,z,") and done.stdout.count(b"\n") == 1


# --- reproduce's folder: a file in its place, an interrupted run, a failed write ----------


def test_reproduce_out_is_a_file(tmp_path, capsys):
    target = tmp_path / "results"
    target.write_text("keep me")
    assert main(["reproduce", "--out", str(target)]) == 2
    assert "is not a folder" in capsys.readouterr().err
    assert target.read_text() == "keep me"


def test_interrupted_reproduce_leaves_the_folder_as_it_was(tmp_path, capsys, monkeypatch):
    import upu3.app.plotting

    out_dir = tmp_path / "results"
    out_dir.mkdir()
    (out_dir / "fig2_vertical_force.png").write_bytes(b"old figure")
    (out_dir / "notes.txt").write_text("mine")
    real_save = upu3.app.plotting.save_figure
    calls = []

    def interrupted(figure, stem):
        calls.append(stem)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real_save(figure, stem)

    monkeypatch.setattr(upu3.app.plotting, "save_figure", interrupted)
    assert main(["reproduce", "--out", str(out_dir), "--samples", "11"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]  # no staging left
    assert sorted(p.name for p in out_dir.iterdir()) == ["fig2_vertical_force.png", "notes.txt"]
    assert (out_dir / "fig2_vertical_force.png").read_bytes() == b"old figure"


def test_failure_while_writing_leaves_no_partial_file(tmp_path):
    from upu3.io.output import open_output

    target = tmp_path / "table.csv"
    target.write_text("previous")
    with pytest.raises(RuntimeError), open_output(target) as stream:
        stream.write("half a ta")
        raise RuntimeError("disk full")
    assert target.read_text() == "previous"
    assert os.listdir(tmp_path) == ["table.csv"]
