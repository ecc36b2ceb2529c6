"""The cause of the rare segmentation fault (issue 16, item 3), reproduced on purpose.

    python tests/crash_retired_field.py [ROUNDS]

When the program store grows, :meth:`gebt.kernels.interpreter.ProgramBuffer.grow` destroys
the old code field's SNode tree and keeps the Python field object alive (``_retired``, so that
no new field reuses its address in Taichi's kernel cache). Reading anything of such a field
reads freed memory: here its ``shape``, as ``memory_bytes`` did at the end of every evolution
(``meta.json``'s bytes per agent) until commit d2b9672, when a run's store had grown. Whether
that crashes depends on what the freed memory holds by then, so the same run crashed once
and then not in 23 repeats. This script grows buffers, allocates new fields over the freed
memory, and reads the retired fields' shapes: it prints garbage shapes and dies of SIGSEGV
within a few rounds (exit -11; under gdb the frame is ``taichi::lang::SNode::shape_along_axis``).
Nothing in gebt reads a retired field now (``tests/test_store.py`` plants one that fails the
test when read).
"""

import faulthandler
import sys

faulthandler.enable()

import taichi as ti  # noqa: E402

ti.init(arch=ti.cpu, cpu_max_num_threads=1, log_level=ti.ERROR, offline_cache=False)

from gebt.kernels.interpreter import ProgramBuffer  # noqa: E402

keep = []
for k in range(int(sys.argv[1]) if len(sys.argv) > 1 else 50):
    buf = ProgramBuffer(64, 8)
    buf.grow(1 << 12)
    buf.grow(1 << 16)
    fresh = [ti.field(ti.f32, 1 << 14) for _ in range(4)]  # new SNode trees over the freed memory
    for f in fresh:
        f.fill(1.0)
    keep.append((buf, fresh))
    for old in buf._retired:
        print(f"round {k}: a retired field's shape reads as {old.shape}", flush=True)
print("no crash")
