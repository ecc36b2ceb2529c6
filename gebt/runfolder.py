"""Writing result folders: every file atomically, the ``DONE`` marker last.

A file is written to a temporary name in the same folder and renamed into place, so a run
killed midway leaves either the old file or the new one, never half of one, and a folder
without ``DONE`` is simply a run to do again.
"""

import csv
import io
import json
import os
import pathlib
import tempfile

DONE = "DONE"


def atomic_write(path, data):
    """Write text or bytes to ``path`` atomically (temp file + fsync + rename)."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, (bytes, bytearray)) else "w"
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with_suppressed(os.unlink, tmp)
        raise


def with_suppressed(fn, *args):
    try:
        fn(*args)
    except OSError:
        pass


def write_json(path, obj):
    atomic_write(path, json.dumps(obj, indent=1, sort_keys=False, default=_jsonable) + "\n")


def _jsonable(x):
    import numpy as np

    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        return float(x)
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, pathlib.Path):
        return str(x)
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def write_csv(path, rows, fields):
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    atomic_write(path, buf.getvalue())


def is_done(folder):
    return (pathlib.Path(folder) / DONE).exists()


def mark_done(folder):
    atomic_write(pathlib.Path(folder) / DONE, "done\n")
