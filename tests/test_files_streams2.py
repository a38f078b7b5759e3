"""Files and streams, second round: empty path options, an all-or-nothing install into
an existing folder, closed standard streams, inputs that are streams, a full stdout for
every command, a file writable in a folder that is not."""

from __future__ import annotations

import errno
import os
import shutil
import socket
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from conftest import run

import upu3
import upu3.app.reproduce
import upu3.io.transaction
from upu3.app.cli import main

PYTHON = sys.executable
UPU3 = f"{PYTHON!s} -m upu3"
ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


def shell(command: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", "-c", command], capture_output=True, timeout=300, env=dict(os.environ), **kwargs
    )


def as_nobody(*argv: str) -> tuple[int, str]:
    """``upu3 argv`` in a forked child that became the user nobody: its status and
    stderr. Forked, not run anew: the interpreter may sit where nobody cannot read."""
    import pwd

    import upu3.io.mjcf  # noqa: F401 - imported lazily by `export`, before the drop

    if not ROOT:
        pytest.skip("needs root to become nobody")
    nobody = pwd.getpwnam("nobody")
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        status = 99
        try:
            os.close(read)
            os.setgroups([])
            os.setgid(nobody.pw_gid)
            os.setuid(nobody.pw_uid)
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115
            sys.stderr = open(write, "w", closefd=False)  # noqa: SIM115
            status = main(list(argv))
            sys.stderr.flush()
        finally:
            os._exit(status)
    os.close(write)
    with open(read, "rb") as stream:
        err = stream.read().decode()
    _, code = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(code), err


def mjcf_text() -> str:
    from upu3.io.mjcf import mjcf

    return mjcf(upu3.Manipulator.paper())


def one_example(monkeypatch):
    monkeypatch.setattr(upu3.app.reproduce, "EXAMPLES", upu3.app.reproduce.EXAMPLES[:1])


def full_device(folder: Path) -> Path:
    """A /dev/full made in ``folder`` (skips without the right to make devices)."""
    if not ROOT:
        pytest.skip("mknod needs root")
    device = folder / "full"
    try:
        os.mknod(device, 0o666 | stat.S_IFCHR, os.makedev(1, 7))
    except PermissionError:
        pytest.skip("no CAP_MKNOD here")
    return device


def snapshot(folder: Path) -> dict[str, tuple]:
    """Every entry of ``folder``: a link's text, or a file's bytes and mode (an entry
    that is a device is named, never read: /dev/full reads as endless zeros)."""
    entries = {}
    for path in folder.iterdir():
        if path.is_symlink():
            entries[path.name] = ("link", os.readlink(path))
        else:
            entries[path.name] = (path.read_bytes(), stat.S_IMODE(path.stat().st_mode))
    return entries


# --- 1. an empty path option is refused, in one place ---------------------------------


@pytest.mark.parametrize(
    ("argv", "shown"),
    [
        (["reproduce", "--out", ""], "--out ''"),
        (["reproduce", "--out", " "], "--out ' '"),
        (["export", "mjcf", "-o", ""], "-o ''"),
        (["export", "mjcf", "--output", ""], "-o ''"),
        (["simulate", "--forces", ""], "--forces ''"),
        (["solve", "--config", ""], "--config ''"),
        (["reproduce", "--config", ""], "--config ''"),
    ],
)
def test_an_empty_path_is_refused_and_nothing_is_written(
    argv, shown, tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    status, out, err = run(capsys, *argv)
    assert (status, out) == (2, "")
    assert err.startswith(f"upu3: error: {shown}: empty file name") and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_reproduce_out_dash_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, out, err = run(capsys, "reproduce", "--out", "-", "--samples", "3")
    assert (status, out) == (2, "")
    assert err.startswith("upu3: error: --out '-': a folder of files cannot be standard output")
    assert list(tmp_path.iterdir()) == []  # no folder named "-"


def test_the_library_refuses_an_empty_name_too(tmp_path, monkeypatch):
    from upu3.io.output import OutputError, open_output

    monkeypatch.chdir(tmp_path)
    with pytest.raises(upu3.Upu3Error, match="empty folder name"):
        upu3.app.reproduce.reproduce(upu3.Manipulator.paper(), "", samples=3)
    with pytest.raises(OutputError, match="empty file name"), open_output("") as stream:
        stream.write("x")
    with pytest.raises(upu3.Upu3Error, match="empty file name"):
        upu3.Manipulator.from_toml("")
    assert list(tmp_path.iterdir()) == []


# --- 2. a reproduce into an existing folder that fails leaves it as it was ------------


def test_a_full_device_in_an_existing_folder_leaves_the_folder_as_it_was(
    tmp_path, capsys, monkeypatch
):
    one_example(monkeypatch)
    out = tmp_path / "fd"
    assert run(capsys, "reproduce", "--samples", "3", "--out", str(out))[0] == 0
    device = full_device(tmp_path)
    (out / "summary.csv").unlink()
    (out / "summary.csv").symlink_to(device)
    before = snapshot(out)
    status, stdout, err = run(capsys, "reproduce", "--samples", "5", "--out", str(out))
    assert (status, stdout) == (2, "")
    assert err == (
        f"upu3: error: --out {str(out)!r}: cannot write {str(out / 'summary.csv')!r} "
        "(No space left on device)\n"
    )
    assert snapshot(out) == before  # vertical.csv still holds the 3-sample run
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fd", "full"]  # no staging


def _prepared_folder(tmp_path, capsys, monkeypatch) -> tuple[Path, Path]:
    """An existing output folder holding a bit of everything: files of an older run,
    one missing (so new), one with its own bytes and mode, one hard-linked outside,
    one a symbolic link to a file outside."""
    one_example(monkeypatch)
    out = tmp_path / "results"
    assert run(capsys, "reproduce", "--samples", "3", "--out", str(out))[0] == 0
    (out / "fig2_vertical_force.png").unlink()
    (out / "vertical.csv").write_text("mine")
    (out / "vertical.csv").chmod(0o604)
    outside = tmp_path / "linked.csv"
    os.link(out / "tangent_vertical.csv", outside)
    kept = tmp_path / "kept_summary.csv"
    kept.write_text("kept")
    (out / "summary.csv").unlink()
    (out / "summary.csv").symlink_to(kept)
    return out, outside


@pytest.mark.parametrize(
    ("failure", "status"),
    [(OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)), 2), (KeyboardInterrupt(), 130)],
)
def test_a_failure_in_the_middle_of_the_install_puts_everything_back(
    failure, status, tmp_path, capsys, monkeypatch
):
    out, outside = _prepared_folder(tmp_path, capsys, monkeypatch)
    before = snapshot(out)
    outside_bytes = outside.read_bytes()
    real_install = upu3.io.transaction.install
    calls = []

    def failing(staged, destination):
        calls.append(destination.name)
        if len(calls) == 8:  # after the new file, the own-mode file and the links
            raise failure
        real_install(staged, destination)

    monkeypatch.setattr(upu3.io.transaction, "install", failing)
    code, stdout, err = run(capsys, "reproduce", "--samples", "5", "--out", str(out))
    assert len(calls) >= 8 and code == status and stdout == ""
    if status == 2:
        failed = str(out / calls[7])
        assert err == (
            f"upu3: error: --out {str(out)!r}: cannot write {failed!r} (No space left on device)\n"
        )
    monkeypatch.undo()
    assert snapshot(out) == before
    assert os.path.samefile(out / "tangent_vertical.csv", outside)
    assert outside.read_bytes() == outside_bytes
    assert (tmp_path / "kept_summary.csv").read_text() == "kept"
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "kept_summary.csv",
        "linked.csv",
        "results",
    ]


def test_a_link_to_another_file_system_is_replaced(tmp_path, capsys, monkeypatch):
    """The staging folder is beside the output folder; a link in it may point to
    another file system, where no rename reaches: the file is copied across."""
    if os.stat("/dev/shm").st_dev == os.stat(tmp_path).st_dev:
        pytest.skip("/dev/shm is not another file system here")
    one_example(monkeypatch)
    out = tmp_path / "results"
    out.mkdir()
    elsewhere = Path(tempfile.mkdtemp(dir="/dev/shm"))
    try:
        (elsewhere / "summary.csv").write_text("old")
        (out / "summary.csv").symlink_to(elsewhere / "summary.csv")
        status, _, err = run(capsys, "reproduce", "--samples", "3", "--out", str(out))
        assert status == 0, err
        assert (out / "summary.csv").is_symlink()
        assert (elsewhere / "summary.csv").read_text().startswith("example,actuator,")
        assert sorted(p.name for p in elsewhere.iterdir()) == ["summary.csv"]
    finally:
        shutil.rmtree(elsewhere)


# --- 3. standard input closed, or a terminal ------------------------------------------


@pytest.mark.parametrize("path", ["-", "/dev/stdin"])
def test_forces_from_a_closed_stdin_is_one_line(path):
    done = shell(f"{UPU3} simulate --forces {path} <&-")
    assert done.returncode == 2 and done.stdout == b""
    shown = "-" if path == "-" else repr(path)
    assert done.stderr == f"upu3: error: --forces {shown}: standard input is closed\n".encode()


def test_forces_from_a_terminal_is_refused_not_waited_on():
    import pty

    leader, follower = pty.openpty()
    try:
        done = subprocess.run(
            [PYTHON, "-m", "upu3", "simulate", "--forces", "-"],
            stdin=follower,
            capture_output=True,
            timeout=120,
        )
    finally:
        os.close(leader)
        os.close(follower)
    assert done.returncode == 2 and done.stdout == b""
    assert done.stderr.startswith(b"upu3: error: --forces -: standard input is a terminal")


# --- 4. inputs that are streams -------------------------------------------------------


def test_forces_from_a_process_substitution_and_dev_stdin(tmp_path):
    expected = shell(
        f"{UPU3} solve --samples 5 > t.csv && {UPU3} simulate --forces t.csv", cwd=tmp_path
    )
    assert expected.returncode == 0, expected.stderr
    for command in (
        f"{UPU3} simulate --forces <({UPU3} solve --samples 5)",
        f"{UPU3} solve --samples 5 | {UPU3} simulate --forces /dev/stdin",
    ):
        done = shell(command, cwd=tmp_path)
        assert done.returncode == 0, (command, done.stderr)
        assert done.stdout == expected.stdout


def test_config_from_dev_null_and_a_process_substitution(capsys):
    status, paper, _ = run(capsys, "config")
    assert status == 0
    status, out, err = run(capsys, "config", "--config", "/dev/null")
    assert (status, err) == (0, "")
    assert out == paper  # an empty TOML: the paper's manipulator
    toml = r"[joints]\nbase_axis = \"tangent\"\n"
    done = shell(f"{UPU3} config --config <(printf '{toml}')")
    assert done.returncode == 0, done.stderr
    assert 'base_axis = "tangent"' in done.stdout.decode()


def test_a_socket_input_is_refused_with_one_line(tmp_path, capsys):
    path = tmp_path / "s"
    server = socket.socket(socket.AF_UNIX)
    try:
        server.bind(str(path))
        for argv in (["simulate", "--forces", str(path)], ["config", "--config", str(path)]):
            status, out, err = run(capsys, *argv)
            assert (status, out) == (2, "")
            assert err.endswith(f"{str(path)!r}: a socket, not a regular file or a stream\n")
    finally:
        server.close()


def test_an_unreadable_stream_is_named():
    if not ROOT:
        pytest.skip("needs root to drop to nobody")
    top = Path(tempfile.mkdtemp())
    try:
        top.chmod(0o755)
        fifo = top / "pipe"
        os.mkfifo(fifo, 0o600)  # root's: nobody may not read it
        status, err = as_nobody("config", "--config", str(fifo))
    finally:
        shutil.rmtree(top)
    assert status == 2
    assert err == f"upu3: error: --config {str(fifo)!r}: cannot read (Permission denied)\n"


# --- 5. a closed or full stdout, for every command -----------------------------------


@pytest.mark.parametrize("path", ["/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"])
def test_export_to_a_name_of_a_closed_stdout_fails_like_dash(path):
    done = shell(f"{UPU3} export mjcf -o {path} >&-")
    assert done.returncode == 2
    assert done.stderr == (
        f"upu3: error: -o {path!r}: cannot write to standard output (closed)\n".encode()
    )


@pytest.mark.parametrize(
    "command",
    [
        "--help",
        "--version",
        "solve --help",
        "config",
        "check --samples 3",
        "verify --samples 3 --random 0",
        "export mjcf -o -",
        "solve --samples 3",
    ],
)
def test_a_full_stdout_is_the_same_line_for_every_command(command, tmp_path):
    device = full_device(tmp_path)
    done = shell(f"{UPU3} {command} > {device}")
    assert done.returncode == 2
    assert (
        done.stderr == b"upu3: error: cannot write to standard output (No space left on device)\n"
    )


@pytest.mark.parametrize("command", ["--help", "--version", "config"])
def test_a_closed_stdout_fails_for_help_and_version(command):
    done = shell(f"{UPU3} {command} >&-")
    assert done.returncode == 2
    assert done.stderr == b"upu3: error: cannot write to standard output (closed)\n"


def test_reproduce_with_stdout_closed_fails_before_writing(tmp_path):
    done = shell(f"{UPU3} reproduce --samples 3 --out results >&-", cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr == b"upu3: error: cannot write to standard output (closed)\n"
    assert list(tmp_path.iterdir()) == []


# --- 6. a writable file in a folder that is not --------------------------------------


def test_a_writable_file_in_a_read_only_folder_is_written_in_place():
    if not ROOT:
        pytest.skip("needs root to drop to nobody")
    top = Path(tempfile.mkdtemp())
    try:
        top.chmod(0o755)
        folder = top / "ro"
        folder.mkdir(mode=0o755)  # root's: nobody may not add a name here
        existing = folder / "existing.xml"
        existing.write_text("old")
        existing.chmod(0o666)
        inode = existing.stat().st_ino
        status, err = as_nobody("export", "mjcf", "-o", str(existing))
        assert status == 0, err
        assert existing.read_text() == mjcf_text()
        assert existing.stat().st_ino == inode and stat.S_IMODE(existing.stat().st_mode) == 0o666
        assert sorted(p.name for p in folder.iterdir()) == ["existing.xml"]
        status, err = as_nobody("export", "mjcf", "-o", str(folder / "new.xml"))
        assert status == 2
        assert err == (
            f"upu3: error: -o {str(folder / 'new.xml')!r}: cannot write (Permission denied)\n"
        )
    finally:
        shutil.rmtree(top)
