"""Scripted leaves: leaf providers for tests and benchmarks, with no world behind them.

Both implement the interpreter's leaf interface (``leaf(agent, behaviour, obj, ordinal, step)``,
see :mod:`gebt.kernels.interpreter`) and ignore the behaviour and object: a leaf's status depends
only on the agent, the leaf's ordinal (its preorder number in the agent's tree) and the step.

- :class:`ScriptedLeaves`: statuses from a table ``status[agent, ordinal, tick]``
  (``tick = step % n_ticks``), optionally recording every agent's ordered list of leaves
  ticked per tick (``trace``), for differential tests.
- :class:`HashLeaves`: a status from a cheap integer hash of (seed, agent, ordinal, step),
  for benchmarks (no memory traffic of its own, a shift per leaf in its default mode).
"""

import numpy as np
import taichi as ti

from gebt.kernels import bytecode as bc
from gebt.kernels import rng


@ti.data_oriented
class ScriptedLeaves:
    """Leaf statuses from a table, indexed by agent, leaf ordinal and tick.

    Args:
        statuses: int array ``[n_agents, n_leaves, n_ticks]`` of SUCCESS / FAILURE / RUNNING;
            step ``s`` reads tick ``s % n_ticks``; an ordinal beyond ``n_leaves`` fails
        record: also record the ordinals ticked: ``trace[agent, tick, k]`` is the k-th leaf
            that agent ticked at that tick, ``trace_len[agent, tick]`` how many (at most
            ``max_trace`` are stored; the count goes on)
        max_trace: trace entries kept per agent and tick (default ``n_leaves``)
    """

    def __init__(self, statuses, record=False, max_trace=None):
        statuses = np.asarray(statuses, np.int32)
        if statuses.ndim != 3:
            raise ValueError("statuses must be [n_agents, n_leaves, n_ticks]")
        self.n_agents, self.n_leaves, self.n_ticks = statuses.shape
        self.record = bool(record)
        self.table = ti.field(ti.i32, shape=statuses.shape)
        self.table.from_numpy(statuses)
        if self.record:
            self.max_trace = int(max_trace or self.n_leaves)
            self.trace = ti.field(ti.i32, shape=(self.n_agents, self.n_ticks, self.max_trace))
            self.trace_len = ti.field(ti.i32, shape=(self.n_agents, self.n_ticks))
            self.clear_trace()

    def clear_trace(self):
        self.trace.fill(-1)
        self.trace_len.fill(0)

    def traces(self, tick):
        """The ordered list of ordinals each agent ticked at ``tick`` (a list of lists)."""
        t = self.trace.to_numpy()[:, tick % self.n_ticks]
        n = self.trace_len.to_numpy()[:, tick % self.n_ticks]
        return [t[a, : min(n[a], self.max_trace)].tolist() for a in range(self.n_agents)]

    @ti.func
    def leaf(self, agent, behaviour, obj, ordinal, step):
        t = step % self.n_ticks
        st = bc.FAILURE
        if ordinal < self.n_leaves:
            st = self.table[agent, ordinal, t]
        if ti.static(self.record):
            k = self.trace_len[agent, t]
            if k < self.max_trace:
                self.trace[agent, t, k] = ordinal
            self.trace_len[agent, t] = k + 1
        return st


# Multipliers that spread the key words before the lowbias32 finaliser (gebt.kernels.rng.mix32).
H_AGENT = 0x9E3779B1
H_ORDINAL = 0x85EBCA77
H_STEP = 0xC2B2AE3D


@ti.func
def hash4(seed, agent, ordinal, step):
    """A 32-bit hash of four integers (unsigned arithmetic, wraps)."""
    return rng.mix32(ti.cast(seed, ti.u32) + ti.cast(agent, ti.u32) * ti.u32(H_AGENT)
                     + ti.cast(ordinal, ti.u32) * ti.u32(H_ORDINAL) + ti.cast(step, ti.u32) * ti.u32(H_STEP))


@ti.data_oriented
class HashLeaves:
    """Cheap pseudo-random leaf statuses from a hash of (seed, agent, ordinal, step).

    With the defaults (``p_success=0.5``, ``p_running=0``) leaf ``k`` succeeds when bit
    ``k % 32`` of ``hash4(seed, agent, k // 32, step)`` is 0 and fails otherwise: for the
    first 32 leaves of a tree that is one hash per agent and tick, which the compiler hoists
    out of the tick loop, so a leaf costs a shift. Otherwise leaf ``k`` draws
    ``h = hash4(seed, agent, k, step)`` and succeeds when ``h < t_success``, returns RUNNING
    when ``t_success <= h < t_running`` (see :func:`thresholds`) and fails otherwise.

    Reproducible and independent of thread count; ``gebt.cli.benchmarks.bt.hash_status``
    computes the same statuses on the host.
    """

    def __init__(self, seed=0, p_success=0.5, p_running=0.0):
        if not (0 <= p_success and 0 <= p_running and p_success + p_running <= 1):
            raise ValueError("need 0 <= p_success, p_running and p_success + p_running <= 1")
        self.seed = int(seed) & 0xFFFFFFFF
        self.bits = p_success == 0.5 and p_running == 0
        self.t_success, self.t_running = thresholds(p_success, p_running)

    @ti.func
    def leaf(self, agent, behaviour, obj, ordinal, step):
        st = bc.FAILURE
        if ti.static(self.bits):
            h = hash4(self.seed, agent, 0, step)  # loop-invariant: hoisted
            if ordinal >= 32:
                h = hash4(self.seed, agent, ordinal >> 5, step)
            st = ti.cast((h >> ti.cast(ordinal & 31, ti.u32)) & ti.u32(1), ti.i32)  # 1 = FAILURE
        else:
            h = hash4(self.seed, agent, ordinal, step)
            if h < ti.u32(self.t_success):
                st = bc.SUCCESS
            elif h < ti.u32(self.t_running):
                st = bc.RUNNING
        return st


def thresholds(p_success, p_running):
    """Hash thresholds: ``h < t_success`` succeeds, ``t_success <= h < t_running`` runs."""
    t_s = min(int(p_success * 2**32), 2**32 - 1)
    t_r = min(int((p_success + p_running) * 2**32), 2**32 - 1)
    return t_s, t_r
