"""The machine a benchmark ran on and where its figures go: the CPU model, the library
versions (numba's LLVM among them), a fresh process's import and first-result times, and
the data file of the documentation's performance page (``benchmarks/bench_kernel.py``)."""

from __future__ import annotations

import json
import os
import platform
import re
import subprocess
import sys

import numpy as np


def fresh_process_times() -> dict:
    """``import upu3`` alone, its peer ``import numpy`` alone, and import + first kernel
    result (kernel cached), each in a fresh process (best of three)."""
    code_import = (
        "import time; t = time.perf_counter(); import upu3; print(time.perf_counter() - t)"
    )
    code_numpy = (
        "import time; t = time.perf_counter(); import numpy; print(time.perf_counter() - t)"
    )
    code_first = (
        "import time; t = time.perf_counter(); import numpy as np, upu3; "
        "m = upu3.Manipulator.paper(); "
        "upu3.inverse_dynamics(m, m.central_position, np.zeros(3), np.zeros(3), reactions=False); "
        "print(time.perf_counter() - t)"
    )
    subprocess.run([sys.executable, "-c", code_first], check=True, capture_output=True)  # cache
    times = {}
    for name, code in (
        ("import", code_import),
        ("import numpy", code_numpy),
        ("first result", code_first),
    ):
        runs = [
            float(
                subprocess.run(
                    [sys.executable, "-c", code], check=True, capture_output=True, text=True
                ).stdout
            )  # fmt: skip
            for _ in range(3)
        ]
        times[name] = min(runs)
    return times


def cpu_model() -> str:
    """The processor's model name (``/proc/cpuinfo``), else what ``platform`` says."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return model


def versions() -> dict:
    """Python's and the libraries' versions the figures were measured with (Pinocchio's
    only when it is installed)."""
    import llvmlite.binding
    import numba

    import upu3

    found = {
        "python": platform.python_version(),
        "upu3": upu3.__version__,
        "numpy": np.__version__,
        "numba": numba.__version__,
        "llvm": ".".join(map(str, llvmlite.binding.llvm_version_info)),
    }
    try:
        import pinocchio

        found["pinocchio"] = pinocchio.__version__
    except ImportError:
        pass
    return found


def machine() -> str:
    found = versions()
    load = f", load average {os.getloadavg()[0]:.1f}"
    return (
        f"machine: {cpu_model()}, {os.cpu_count()} cores{load}; Python {found['python']}, "
        f"numpy {found['numpy']}, numba {found['numba']} (LLVM {found['llvm']})"
    )


def machine_slug(model: str, cores: int | None) -> str:
    """The data file's name for a machine: its CPU model and core count in lower case,
    words joined by ``-`` (``intel-xeon-cpu-2-20ghz-2-cores``)."""
    words = re.sub(r"\(r\)|\(tm\)|\bcpu\b|@", " ", model.lower())
    words = re.sub(r"[^a-z0-9]+", "-", words).strip("-")
    return f"{words}-{cores}-cores"


def write_data(folder: str, record: dict) -> str:
    """``record`` as ``folder/<machine>.json`` (through upu3's output module: complete or
    not at all); the path written."""
    from upu3.io.output import open_output

    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, record["machine"]["slug"] + ".json")
    with open_output(path, option="--data") as stream:
        stream.write(json.dumps(record, indent=2) + "\n")
    return path
