"""Checkpoints of an evolution: its whole state in one file, to go on after an interruption.

A run that dies (a killed batch, the end of a machine's session) would otherwise start again
from step 0; long dense evolutions (hours a run) then never finish. :func:`save` writes
everything the rest of the evolution depends on, and :func:`restore` puts it back into a
freshly built :class:`gebt.evolution.geese.Evolution` of the same config, so that the resumed
evolution goes on exactly as the uninterrupted one would: the same history, genomes and
fitness, bit for bit (tests/test_checkpoint.py), on any thread count.

What the state is:

- every Taichi field of the world and of the genome exchange (agents, items, cells, fitness,
  repositories, the programs' code and tick state), found by walking the kernel objects'
  attributes; the program buffer is grown to the saved size first;
- on the host: the genome pool, the random generator, the program store's allocation, the
  step counter, the history and the counters and clocks of the timings.

The mapper's caches are left out: they only make mapping faster, never change its result.
The file is one ``.npz`` (numpy arrays, no pickled code objects): arrays by field path, plus
the host state as a pickle in one byte array, plus a header that names the config, the
format and the code (versions and a digest of gebt's source). A checkpoint of another config,
format or code is refused (:class:`CheckpointMismatch`): the caller starts afresh.
"""

import io
import os
import pathlib
import pickle
import zipfile

import numpy as np

FORMAT = 1
_HOST = "__host__"
_HEADER = "__header__"


class CheckpointMismatch(Exception):
    """The checkpoint is not of this evolution (config, format or code revision): start afresh."""


def _kernel_object(obj):
    return type(obj).__module__.startswith("gebt.kernels.")


def device_fields(evo):
    """Every Taichi field the evolution's state lives in, by a stable path
    (``world.state.agent_x``, ``geese.repo_id``, ...), each once."""
    import taichi as ti

    world = evo.world
    roots = [("world.state", world.state), ("world.field", world.field), ("world.fitness", world.fitness),
             ("world.programs", world.programs), ("geese", evo.geese), ("world.behaviours", world.behaviours),
             ("world.interpreter", world.interpreter), ("world.resolver", world.resolver)]
    seen, out = set(), {}

    def visit(path, obj):
        if id(obj) in seen:
            return
        seen.add(id(obj))
        for name, value in vars(obj).items():
            if isinstance(value, ti.Field):
                # A program buffer's retired code fields have no memory left (their tree is
                # destroyed); only the attribute ``code`` names the live one.
                if id(value) not in seen:
                    seen.add(id(value))
                    out[f"{path}.{name}"] = value
            elif _kernel_object(value):
                visit(f"{path}.{name}", value)

    for path, obj in roots:
        visit(path, obj)
    return out


def _host_state(evo):
    store = evo.store
    return {
        "pool": evo.pool,
        "rng": evo.rng.bit_generator.state,
        "genetic_steps": evo.genetic_steps,
        "history": evo.history,
        "host_seconds": evo.host_seconds,
        "device_seconds": evo.device_seconds,
        "clock": dict(evo.clock.seconds),
        "step_index": evo.world.step_index,
        "credited_at_start": evo.world._credited_at_start,
        "store": {"offset": store.offset, "slot": store.slot, "length": store.length, "top": store.top,
                  "stats": dict(store.stats), "capacity_words": store.programs.capacity_words},
    }


def header(cfg, n_agents):
    """What a checkpoint must match to be resumed: the format, the config (as YAML), the
    number of agents and the code (the versions of gebt, Taichi and numpy, and a digest of
    gebt's source files, :func:`gebt.provenance.code_digest`): a run is never finished by
    other code than started it, while a commit of docs or tests leaves its checkpoint good."""
    from gebt.config import dump_yaml
    from gebt.provenance import code_digest, versions

    v = versions()
    code = {"gebt": v["gebt"], "taichi": v["taichi"], "numpy": v["numpy"], "source": code_digest()}
    return {"format": FORMAT, "config": dump_yaml(cfg), "agents": int(n_agents), "code": code}


def save(evo, path, extra=None):
    """Write the evolution's state to ``path`` (atomically: a reader never sees half a file);
    ``extra`` is any picklable value handed back by :func:`restore` (the caller's clock)."""
    path = pathlib.Path(path)
    arrays = {name: field.to_numpy() for name, field in device_fields(evo).items()}
    host = _host_state(evo)
    host["extra"] = extra
    arrays[_HOST] = np.frombuffer(pickle.dumps(host, protocol=pickle.HIGHEST_PROTOCOL), np.uint8)
    arrays[_HEADER] = np.frombuffer(pickle.dumps(header(evo.cfg, evo.n_agents)), np.uint8)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    with open(tmp, "wb") as f:
        np.savez(f, **arrays)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _read(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
        npz = np.load(io.BytesIO(data), allow_pickle=False)
        return {name: npz[name] for name in npz.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:  # a truncated or foreign file
        raise CheckpointMismatch(f"{path} cannot be read ({exc})") from None


def restore(evo, path):
    """Load checkpoint ``path`` into ``evo``, a freshly built Evolution of the same config;
    returns the ``extra`` it was saved with. Raises :class:`CheckpointMismatch` (before
    changing anything) when the checkpoint is of another config, format or code revision."""
    arrays = _read(path)
    try:
        saved = pickle.loads(arrays.pop(_HEADER).tobytes())
    except KeyError:
        raise CheckpointMismatch(f"{path} is not a gebt checkpoint") from None
    want = header(evo.cfg, evo.n_agents)
    for key, what in (("format", "file format"), ("agents", "number of agents"), ("code", "code"),
                      ("config", "config")):
        if saved.get(key) != want[key]:
            raise CheckpointMismatch(f"{path} was written with another {what} ({saved.get(key)!r}, here {want[key]!r})"
                                     if key != "config" else f"{path} was written with another config")
    host = pickle.loads(arrays.pop(_HOST).tobytes())  # written by save() above: our own data
    fields = device_fields(evo)
    if set(fields) != set(arrays):
        raise CheckpointMismatch(f"{path} holds other fields than this evolution's")
    code = "world.programs.code"  # the one field that grows: its size is checked below
    for name, field in fields.items():
        if name != code and tuple(field.shape) != arrays[name].shape:
            raise CheckpointMismatch(f"{path}: field {name} has shape {arrays[name].shape}, here {tuple(field.shape)}")
    store = evo.store
    s = host["store"]
    if arrays[code].shape != (s["capacity_words"],) or s["capacity_words"] < store.programs.capacity_words:
        raise CheckpointMismatch(f"{path}: its program buffer does not fit this evolution's")
    store.programs.grow(s["capacity_words"], keep_words=0)
    fields = device_fields(evo)  # with the grown code field
    for name, field in fields.items():
        field.from_numpy(arrays[name])
    store.offset, store.slot, store.length, store.top = s["offset"], s["slot"], s["length"], s["top"]
    store.stats = s["stats"]
    evo.pool = host["pool"]
    evo.rng.bit_generator.state = host["rng"]
    evo.genetic_steps = host["genetic_steps"]
    evo.history = host["history"]
    evo.host_seconds, evo.device_seconds = host["host_seconds"], host["device_seconds"]
    evo.clock.seconds.clear()
    evo.clock.seconds.update(host["clock"])
    evo.world.step_index = host["step_index"]
    evo.world._credited_at_start = host["credited_at_start"]
    return host["extra"]


DEFAULT_MINUTES = 10.0  # a run folder's evolution is saved this often (wall time)
FILE = "evolution.ckpt.npz"  # its name in a run folder
_CHUNK = 100  # steps between two looks at the clock


class Checkpointer:
    """Saves an evolution into ``path`` every ``minutes`` minutes of wall time (0: never),
    and resumes one from it (:meth:`resume`). ``before_s`` is the evolution time spent
    before this process took over and ``resumed_step`` the step it took over at (both 0 for
    a fresh start), so that timings add up and meta.json can say so."""

    def __init__(self, path, minutes=DEFAULT_MINUTES, stream=None):
        import sys
        import time

        self.path, self.minutes = pathlib.Path(path), float(minutes)
        if self.minutes < 0:
            raise ValueError("checkpoint minutes must be at least 0")
        self.stream = sys.stderr if stream is None else stream
        self.before_s = 0.0
        self.resumed_step = 0  # the step a resume went on from (0: a fresh start)
        self._clock = time.monotonic
        self._started = self._last = self._clock()

    @property
    def enabled(self):
        return self.minutes > 0

    def resume(self, evo):
        """Load the checkpoint into ``evo`` (freshly built) if there is one of this evolution;
        returns the step it resumes from (0: none, or one of another config or code, which is
        said and removed)."""
        if not self.path.exists():
            return 0
        if not self.enabled:
            self.path.unlink()  # checkpoints are off: a stale one must not be taken later
            return 0
        try:
            extra = restore(evo, self.path)
        except CheckpointMismatch as exc:
            print(f"gebt: {exc}: evolving from step 0 instead", file=self.stream, flush=True)
            self.path.unlink()
            return 0
        self.before_s = float((extra or {}).get("evolution_s", 0.0))
        step = self.resumed_step = evo.world.step_index
        print(f"gebt: resuming the evolution at step {step} from {self.path}", file=self.stream, flush=True)
        self._started = self._last = self._clock()
        return step

    def elapsed_s(self):
        """Evolution seconds so far, before this process and in it."""
        return self.before_s + self._clock() - self._started

    def maybe_save(self, evo):
        """Save when ``minutes`` have passed since the last save (or the start), and say so
        (a line on the stream: a long run's log shows how far it has come)."""
        if self.enabled and self._clock() - self._last >= 60 * self.minutes:
            t0 = self._clock()
            save(evo, self.path, extra={"evolution_s": self.elapsed_s()})
            self._last = self._clock()
            size = self.path.stat().st_size / 1e6
            print(f"gebt: checkpoint at step {evo.world.step_index} ({size:.1f} MB in {self._last - t0:.1f} s): "
                  f"{self.path}", file=self.stream, flush=True)

    def discard(self):
        """Remove the checkpoint (the run it belongs to is finished)."""
        self.path.unlink(missing_ok=True)


def run_in_chunks(evo, steps, progress=None, checkpointer=None):
    """Run ``evo`` up to step ``steps`` (from wherever it is), saving checkpoints on the way."""
    while evo.world.step_index < steps:
        n = steps - evo.world.step_index
        if checkpointer is not None and checkpointer.enabled:
            n = min(n, _CHUNK)
        evo.run(n, progress=progress)
        if checkpointer is not None:
            checkpointer.maybe_save(evo)
