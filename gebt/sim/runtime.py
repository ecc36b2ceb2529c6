"""The Taichi runtime of a process: its environment, ``ti.init``, fresh processes, the world cache.

Everything that sets Taichi up lives here, and nothing else calls ``ti.init``:

- the environment: importing this module sets ``TI_SKIP_VERSION_CHECK`` and
  ``ENABLE_TAICHI_HEADER_PRINT`` (unless already set), before anything imports taichi (Taichi
  prints a banner on import and a line on ``ti.init`` to stdout, which would corrupt the
  commands' ``--json`` output); :func:`set_offline_cache` points Taichi's kernel cache elsewhere;
- :func:`init_taichi`: ``ti.init`` once per process (or again, with ``reinit``), and
  :func:`taichi_init_args`, what it passed; :func:`compile_options`: the compile mode
  (``GEBT_COMPILE``); :func:`probe_arch`: whether a backend really runs;
- :func:`in_fresh_process`: a call in a fresh spawned process (its own ``ti.init``);
- :class:`WorldCache`: test-phase worlds kept for reuse within the process (they die with the
  runtime, so :func:`init_taichi` with ``reinit`` empties every cache);
- :func:`field_trees`, :func:`check_field_room`: how many Taichi field trees this process holds,
  and a clear error before it runs out of them (Taichi crashes beyond its limit);
- :func:`keep_freed_memory`: the C heap keeps freed memory for reuse (``GEBT_MALLOC``),
  called by :func:`init_taichi`.

Importing this module imports neither taichi nor numpy.
"""

import contextlib
import os
import sys

_ENVIRONMENT = {"TI_SKIP_VERSION_CHECK": "ON", "ENABLE_TAICHI_HEADER_PRINT": "False"}

_TI_STATE = {"initialised": False, "args": None}
_CACHES = []  # every WorldCache of this process


def quiet_environment():
    """Taichi's environment variables for this process: no version check, no banner (values
    already set are kept). Runs on import of this module; idempotent."""
    for name, value in _ENVIRONMENT.items():
        os.environ.setdefault(name, value)


quiet_environment()


def set_offline_cache(path):
    """Keep Taichi's offline kernel cache in ``path`` (before :func:`init_taichi`)."""
    os.environ["TI_OFFLINE_CACHE_FILE_PATH"] = str(path)


COMPILE_ENV = "GEBT_COMPILE"
# ti.init options of each compile mode. "fast" skips Taichi's own IR optimisations and LLVM's
# (measured on the 2-core VM, 2026-12-22: the golden set compiles about 2x faster and the
# test phase steps 15-40 % slower), for runs that compile more than they step (short runs,
# the test suite). Results are bit for bit the same: tests/test_golden.py runs the golden set
# in both modes.
_COMPILE_MODES = {"optimized": {}, "fast": {"advanced_optimization": False, "cfg_optimization": False, "opt_level": 0}}


def compile_options():
    """The extra ``ti.init`` options of the compile mode ``GEBT_COMPILE`` names: ``optimized``
    (the default: Taichi's own) or ``fast`` (see ``_COMPILE_MODES``)."""
    from gebt.errors import GebtError

    mode = os.environ.get(COMPILE_ENV, "").strip().lower() or "optimized"
    if mode not in _COMPILE_MODES:
        raise GebtError(f"{COMPILE_ENV}={os.environ[COMPILE_ENV]!r}: expected one of {', '.join(_COMPILE_MODES)}")
    return dict(_COMPILE_MODES[mode])


MALLOC_ENV = "GEBT_MALLOC"
_MALLOC_STATE = {"applied": None}


def keep_freed_memory():
    """Make glibc's malloc serve every allocation from its heap and keep freed memory there
    (``mallopt``: no mmap, no trimming), once per process; returns whether that holds now.

    Why: the genetic step allocates arrays of tens to hundreds of MB every step (a dense
    evolution's candidates: rows x candidates x codons). glibc maps each allocation above 32 MB
    afresh and unmaps it on free, so every step pays page faults on all of it (a betr foraging
    evolution of 64 arenas spent 11-13 % of its time in the kernel; with this, 2 %, and about
    11 % less wall time, docs/PERFORMANCE.md). Results cannot change: only where memory comes from
    does. The cost: a process keeps its peak heap until it exits. ``GEBT_MALLOC=system``
    leaves malloc alone; on a C library without ``mallopt`` nothing happens.
    """
    if _MALLOC_STATE["applied"] is not None:
        return _MALLOC_STATE["applied"]
    applied = False
    if os.environ.get(MALLOC_ENV, "").strip().lower() != "system":
        try:
            import ctypes

            libc = ctypes.CDLL(None)
            m_trim_threshold, m_mmap_max = -1, -4  # malloc.h
            applied = bool(libc.mallopt(m_mmap_max, 0)) and bool(libc.mallopt(m_trim_threshold, 2**31 - 1))
        except (OSError, AttributeError):  # not glibc: applied stays False
            pass
    _MALLOC_STATE["applied"] = applied
    return applied


def init_taichi(arch="cpu", threads=0, debug=False, reinit=False, profiler=False):
    """``ti.init`` once per process (later calls with other arguments are ignored, with the
    first call's settings kept). ``threads`` 0 means all cores. Returns the taichi module.

    ``reinit``: reset Taichi first (all fields and kernels are dropped) and initialise it with
    these settings; a worker that runs many jobs in one process uses it between jobs.
    """
    quiet_environment()
    keep_freed_memory()
    import taichi as ti

    if reinit and _TI_STATE["initialised"]:
        WorldCache.clear_all()  # worlds of the old runtime are gone with it
        ti.reset()
        _TI_STATE["initialised"] = False
    if _TI_STATE["initialised"]:
        return ti
    # A test session (or another caller) may have initialised Taichi already.
    try:
        from taichi.lang import impl

        if impl.get_runtime().prog is not None:
            _TI_STATE["initialised"] = True
            return ti
    except Exception:  # noqa: BLE001, S110 # pragma: no cover - internal API changed
        pass
    archs = {"cpu": ti.cpu, "cuda": ti.cuda, "vulkan": ti.vulkan}
    kwargs = {"arch": archs[arch], "default_ip": ti.i32, "default_fp": ti.f32, "random_seed": 0, "log_level": ti.WARN,
              "debug": debug, "kernel_profiler": bool(profiler), **compile_options()}
    if arch == "cpu":
        kwargs["cpu_max_num_threads"] = int(threads) if threads else (os.cpu_count() or 1)
    with contextlib.redirect_stdout(sys.stderr):
        ti.init(**kwargs)
    _TI_STATE.update(initialised=True, args=kwargs)
    return ti


def taichi_init_args():
    """The keyword arguments :func:`init_taichi` passed to ``ti.init`` in this process (a copy;
    empty when it has not initialised Taichi, e.g. a test session did)."""
    return dict(_TI_STATE["args"] or {})


def probe_arch(arch):
    """Whether Taichi really runs on ``arch`` here (it falls back to the CPU otherwise):
    ``(ok, what)``, ``what`` the backend it got or why it failed. Silences this process's
    stdout and stderr for good (Taichi's start-up lines): run it in a fresh process
    (:func:`in_fresh_process`)."""
    quiet_environment()
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    import taichi as ti
    from taichi.lang import impl

    try:
        ti.init(arch=getattr(ti, arch), log_level=ti.ERROR)
    except Exception as exc:  # noqa: BLE001 - any failure means: not available
        return False, str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    got = impl.current_cfg().arch
    return got == getattr(ti, arch), str(got)


def in_fresh_process(fn, *args):
    """``fn(*args)`` in a fresh spawned process (its own ``ti.init``, peak memory and
    Taichi state; a process forked after ``ti.init`` hangs); returns its result."""
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(1) as pool:
        return pool.apply(fn, args)


# Taichi 1.7 keeps at most 512 SNode trees ("field trees") per program and crashes (a segfault in
# the next launch, no error) once more are allocated; a tree is made for the fields allocated
# between two kernel launches. A world builds about 6 and never frees them (measured: 12 for a
# first protocol run, 6 more per further run in the same process), so a long-lived process that
# builds hundreds of worlds runs out. ``init_taichi(reinit=True)`` frees them all.
TAICHI_MAX_FIELD_TREES = 512
FIELD_TREE_MARGIN = 64  # room kept for the trees one more world needs


def field_trees():
    """How many field-tree slots this process's Taichi program has used (freed slots are reused,
    so this is the high-water mark of trees alive at once); 0 before ``ti.init``."""
    from taichi.lang import impl

    prog = impl.get_runtime().prog
    return 0 if prog is None else int(prog.get_snode_tree_size())


def check_field_room(what="a world"):
    """Raise :class:`gebt.errors.GebtError` when this process is too close to Taichi's limit on
    field trees to build ``what``, instead of letting Taichi crash in a later launch."""
    used = field_trees()
    if used > TAICHI_MAX_FIELD_TREES - FIELD_TREE_MARGIN:
        from gebt.errors import GebtError

        raise GebtError(
            f"this process has allocated {used} Taichi field trees, near Taichi's limit of "
            f"{TAICHI_MAX_FIELD_TREES} per process (it crashes beyond it), so {what} cannot be built here; "
            "each world takes about 6: build fewer worlds per process (gebt batch gives every run a "
            "process of its own) or reset Taichi between them (init_taichi(reinit=True))"
        )


def world_shape_key(cfg, n_arenas):
    """What a test-phase world's arrays and kernels depend on (not the seed, steps or run count)."""
    import json

    from gebt.config import to_dict

    d = to_dict(cfg)
    for k in ("seed", "record_every", "debug", "threads", "sweep", "evolution", "ge", "fitness", "sampling", "preset"):
        d.pop(k, None)
    d["test"] = {k: v for k, v in d["test"].items() if k in ("start", "agents")}
    return json.dumps(d, sort_keys=True), n_arenas


class WorldCache:
    """Test-phase worlds kept for reuse within a process: a new :class:`gebt.sim.world.World`
    compiles its kernels anew, a kept one of the same shape is only reseeded. Each entry is
    ``(world, attach(world))`` (``attach`` fuses extra state into the world's step once, e.g.
    a replay's frame buffer); the least recently used beyond ``keep`` are dropped.
    ``init_taichi(reinit=True)`` empties every cache: its worlds die with the runtime."""

    def __init__(self, keep, attach=None):
        self.keep, self.attach, self.entries = int(keep), attach, {}
        _CACHES.append(self)

    def get(self, cfg, runs, seed=None, parallel_slots=0):
        """``(world, extra)`` for run indices ``runs``, freshly placed (``parallel_slots``: see
        :class:`gebt.sim.world.World`)."""
        from gebt.sim.world import World

        runs = [int(r) for r in runs]
        key = (world_shape_key(cfg, len(runs)), int(parallel_slots))
        entry = self.entries.pop(key, None)
        if entry is None:
            world = World(cfg, runs=runs, phase="test", seed=seed, parallel_slots=parallel_slots, agent_fitness=False)
            entry = (world, self.attach(world) if self.attach else None)
        else:
            entry[0].debug = cfg.debug
            entry[0].reseed(runs, seed=cfg.seed if seed is None else seed)
        self.entries[key] = entry
        while len(self.entries) > self.keep:
            self.entries.pop(next(iter(self.entries)))
        return entry

    @classmethod
    def clear_all(cls):
        """Empty every cache of this process."""
        for cache in _CACHES:
            cache.entries.clear()
