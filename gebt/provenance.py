"""Where and how a result was computed: the command line, the keys set away from the task's
and preset's defaults, and the machine (host, CPU model, cores, the GPU for a GPU arch).
``meta.json`` of every run and the result folders of ``gebt scale`` and ``gebt profile``
carry it."""

import os
import platform
import shlex
import socket
import subprocess
import sys


def command_line():
    """The command as typed. A spawned worker process inherits its parent's ``sys.argv``, so a
    batch's runs record the ``gebt batch`` command (a Dask worker records its own)."""
    argv = list(sys.argv)
    if argv and os.path.basename(argv[0]) in ("gebt", "__main__.py"):
        argv[0] = "gebt"
    return shlex.join(argv)


def overrides(cfg):
    """{dotted key: value} of every key that differs from the defaults of the config's task
    and preset (what a config file and ``--set`` changed), ``seed`` and ``threads`` aside."""
    from gebt.config import config_from_dict, flat_keys, to_dict

    base = flat_keys(to_dict(config_from_dict({"task": cfg.task, "preset": cfg.preset})))
    now = flat_keys(to_dict(cfg))
    return {k: v for k, v in now.items() if k not in ("seed", "threads") and base.get(k, "<absent>") != v}


def cpu_model():
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


# The vector instruction sets whose presence changes the machine code the JIT emits.
_VECTOR_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512vl", "avx512bw", "avx512dq")


def cpu_target():
    """How the JIT compilers see this CPU: LLVM's name for it (the code is tuned for it, e.g.
    ``znver2``) and its vector instruction sets: Taichi compiles for the host CPU with fast
    math on, so when two runs of the same code and config differ, this tells whether the CPU
    could be why."""
    target = {"llvm": None, "vector": []}
    try:
        from llvmlite import binding  # numba's LLVM binding: installed with gebt

        target["llvm"] = binding.get_host_cpu_name()
    except Exception:  # noqa: BLE001 - only a record: leave it unknown  # pragma: no cover
        pass
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    target["vector"] = [f for f in _VECTOR_FLAGS if f in flags]
                    break
    except OSError:  # pragma: no cover - not Linux
        pass
    return target


def gpu():
    """{name, driver} of the first NVIDIA GPU (nvidia-smi), or None."""
    try:
        out = subprocess.run(["nvidia-smi", "--query-gpu=name,driver_version", "--format=csv,noheader"],
                             capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0 or not out.stdout.strip():
        return None
    name, _, driver = out.stdout.strip().splitlines()[0].partition(",")
    return {"name": name.strip(), "driver": driver.strip()}


def machine(arch="cpu"):
    """The host, OS, CPU model, how the JIT sees the CPU (:func:`cpu_target`) and core count;
    the GPU's name and driver for a GPU arch."""
    info = {"host": socket.gethostname(), "os": platform.platform(), "cpu": cpu_model(),
            "cpu_target": cpu_target(), "cores": os.cpu_count()}
    if arch != "cpu":
        info["gpu"] = gpu()
    return info


def provenance(cfg=None, arch=None):
    """The provenance block of a meta.json."""
    block = {"command": command_line(), "machine": machine(arch or (cfg.arch if cfg is not None else "cpu"))}
    if cfg is not None:
        block["overrides"] = overrides(cfg)
    return block


def git_revision():
    """The checkout's git revision (with ``-dirty`` when tracked files changed), or None outside one."""
    import pathlib

    root = pathlib.Path(__file__).resolve().parents[1]  # gebt/ is at the top of the checkout
    try:
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def code_digest():
    """A digest of gebt's own code: every ``.py`` file of ``gebt``, ``gebt.kernels`` and
    ``gebt.analysis`` (their paths and bytes). Unlike the git revision it ignores commits of
    docs, tests and configs, and it sees uncommitted edits."""
    import hashlib
    import pathlib

    import gebt
    import gebt.analysis
    import gebt.kernels

    h = hashlib.sha256()
    for name, package in (("gebt", gebt), ("kernels", gebt.kernels), ("analysis", gebt.analysis)):
        for root in package.__path__:
            root = pathlib.Path(root)
            for path in sorted(root.rglob("*.py")):
                rel = path.relative_to(root)
                if name == "gebt" and rel.parts[0] in ("kernels", "analysis"):
                    continue  # the two mapped packages are read as their own (a checkout's symlinks)
                h.update(f"{name}/{rel.as_posix()}\0".encode())
                h.update(path.read_bytes())
    return h.hexdigest()[:16]


def versions():
    """The versions of gebt, Taichi, numpy and Python."""
    import numpy
    import taichi

    import gebt

    return {"gebt": gebt.__version__, "taichi": ".".join(map(str, taichi.__version__)), "numpy": numpy.__version__,
            "python": platform.python_version()}


def result_meta(config_path, overrides_given, arch="cpu", **extra):
    """meta.json of a ``gebt scale`` / ``gebt profile`` result folder."""
    import datetime

    return {"config": str(config_path), "set": list(overrides_given), "command": command_line(),
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "versions": versions(), "machine": machine(arch), **extra}
