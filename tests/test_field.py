"""The spatial field: counting-sort binning (both implementations), footprints, neighbours."""

import numpy as np
import pytest

from gebt.kernels import bytecode as bc
from gebt.kernels.field import Field, cover_dtype, static_cover
from gebt.kernels.world_state import Dims, WorldState

NX, NY, CELL, X0, Y0 = 36, 36, 10.0, -180.0, -180.0  # 1296 cells: more than one scan block


def test_footprints_follow_the_spec():
    # The maintenance layout: hub at the centre, an obstacle on the east border, r 20.
    kinds = np.array([0, 2, 1, 1])
    xs = np.array([0.0, 100.0, -40.0, 0.0])
    ys = np.array([0.0, 0.0, -40.0, 0.0])
    rs = np.array([10.0, 20.0, 20.0, 15.0])
    cover, ax, ay = static_cover(kinds, xs, ys, rs, nx=20, ny=20, cell_size=10.0, x_min=-100.0, y_min=-100.0)
    def cells(slot, sid):
        return {(c % 20, c // 20) for c in np.flatnonzero(cover[:, slot] == sid)}

    assert cells(0, 0) == {(10, 10)}  # r <= cell: the centre's cell, [0, 10) x [0, 10)
    # r 20: k = 2, a 5 x 5 block around (20, 10), clipped to the world: columns 18, 19.
    assert cells(2, 1) == {(x, y) for x in (18, 19) for y in range(8, 13)}
    assert cells(1, 2) == {(x, y) for x in range(4, 9) for y in range(4, 9)}
    # r 15: k = 1, 3 x 3; where two sites overlap the lower id is recorded.
    assert cells(1, 3) == {(x, y) for x in range(9, 12) for y in range(9, 12)} - cells(1, 2)
    assert (ax[0], ay[0]) == (5.0, 5.0)
    assert (ax[1], ay[1]) == (95.0, 5.0)  # the centre's cell clamped into the world
    assert (ax[2], ay[2]) == (-35.0, -35.0)


@pytest.mark.parametrize("n_static", [32768, 32769])
def test_the_cover_table_holds_every_static_id(ti_cpu, n_static):
    # int16 while the highest id (n_static - 1) fits, int32 beyond: either way the ids read
    # back through `covers` as written, the highest and NO_ID (-1) included.
    import taichi as ti

    from gebt.kernels.world_state import NO_ID

    assert cover_dtype(n_static) == (np.int16 if n_static == 32768 else np.int32)
    dims = Dims(n_arenas=1, agents_per_arena=2, items_per_arena=1, n_static=n_static, nx=4, ny=2,
                cell_size=CELL, x_min=X0, y_min=Y0, max_carry=1)
    field = Field(WorldState(dims), per_arena=True)
    assert field.cover.dtype == (ti.i16 if n_static == 32768 else ti.i32)
    table = np.full((8, 3), NO_ID, np.int64)
    table[1, 0], table[6, 2], table[7, 1] = n_static - 1, 12345, 0
    field.load_cover(table)

    @ti.kernel
    def read(out: ti.types.ndarray(dtype=ti.i32, ndim=2)):
        for c in range(8):
            for k in range(3):
                out[c, k] = field.covers(c, k)

    got = np.zeros((8, 3), np.int32)
    read(got)
    assert got.tolist() == table.tolist()


@pytest.fixture(scope="module")
def grid(ti_cpu):
    """A bare state + two fields over the same arrays: per-arena and atomic binning."""
    dims = Dims(n_arenas=3, agents_per_arena=700, items_per_arena=400, n_static=1, nx=NX, ny=NY,
                cell_size=CELL, x_min=X0, y_min=Y0, max_carry=2)
    state = WorldState(dims)
    return state, Field(state, per_arena=True), Field(state, per_arena=False)


def _fill(state, rng):
    d = state.dims
    n, m = d.n_agents, d.n_items
    ax = rng.uniform(X0, -X0, n).astype(np.float32)
    ay = rng.uniform(Y0, -Y0, n).astype(np.float32)
    ax[:50] = 0.0  # exactly on cell boundaries: cells are half-open [lo, lo + 10)
    ay[:50] = rng.choice([-10.0, 0.0, 10.0], 50)
    ax[50:100] = X0  # the world's lower edge belongs to the first cell
    ax[100:400] = rng.uniform(-3, 3, 300)  # a crowd
    ay[100:400] = rng.uniform(-3, 3, 300)
    ix = rng.uniform(X0, -X0, m).astype(np.float32)
    iy = rng.uniform(Y0, -Y0, m).astype(np.float32)
    carrier = np.full(m, -1, np.int32)
    carried = rng.random(m) < 0.2
    carrier[carried] = rng.integers(0, n, carried.sum())
    types = rng.choice([bc.OBJ_FOOD, bc.OBJ_DEBRIS], m).astype(np.int32)
    signal = np.where(rng.random(n) < 0.1, 0, -1).astype(np.int32)
    state.agent_x.from_numpy(ax)
    state.agent_y.from_numpy(ay)
    state.agent_signal.from_numpy(signal)
    state.any_signal[None] = 1  # what the resolve loops set when a signal is published
    state.item_x.from_numpy(ix)
    state.item_y.from_numpy(iy)
    state.item_carrier.from_numpy(carrier)
    state.item_type.from_numpy(types)
    return ax, ay, ix, iy, carrier, types, signal


def _cells(arena, x, y):
    cx = np.floor((x.astype(np.float64) - X0) / CELL).astype(int)
    cy = np.floor((y.astype(np.float64) - Y0) / CELL).astype(int)
    return arena * NX * NY + cy * NX + cx


@pytest.mark.parametrize("which", [1, 2], ids=["per_arena", "atomic"])
def test_binning_matches_a_brute_force_sort(grid, which):
    state, field = grid[0], grid[which]
    d = state.dims
    rng = np.random.default_rng(which)
    ax, ay, ix, iy, carrier, types, signal = _fill(state, rng)
    field.rebuild()
    a_arena = np.repeat(np.arange(d.n_arenas), d.agents_per_arena)
    i_arena = np.repeat(np.arange(d.n_arenas), d.items_per_arena)
    a_cell = _cells(a_arena, ax, ay)
    i_cell = np.where(carrier < 0, _cells(i_arena, ix, iy), -1)
    assert np.array_equal(field.agent_cell.to_numpy(), a_cell)
    assert np.array_equal(field.item_cell.to_numpy(), i_cell)
    count = field.cell_agent_count.to_numpy()
    start = field.cell_agent_end.to_numpy() - count
    lists = field.cell_agents.to_numpy()
    types_count = field.cell_type_count.to_numpy()
    icount = types_count.sum(axis=1)
    istart = field.cell_item_end.to_numpy() - icount
    ilists = field.cell_items.to_numpy()
    assert np.array_equal(count, np.bincount(a_cell, minlength=d.n_cells))
    assert np.array_equal(icount, np.bincount(i_cell[i_cell >= 0], minlength=d.n_cells))
    assert np.array_equal(field.cell_signal_count.to_numpy(), np.bincount(a_cell[signal >= 0], minlength=d.n_cells))
    food = (i_cell >= 0) & (types == bc.OBJ_FOOD)
    assert np.array_equal(types_count[:, 0], np.bincount(i_cell[food], minlength=d.n_cells))
    for c in range(d.n_cells):
        assert sorted(lists[start[c]:start[c] + count[c]]) == np.flatnonzero(a_cell == c).tolist()
        assert sorted(ilists[istart[c]:istart[c] + icount[c]]) == np.flatnonzero(i_cell == c).tolist()
    # Each arena's agents occupy that arena's slot range (free items too, but carried ones
    # are not listed, so only agents fill their range exactly).
    A = d.agents_per_arena
    for k in range(d.n_arenas):
        assert set(lists[k * A:(k + 1) * A]) == set(range(k * A, (k + 1) * A))


def test_both_binnings_agree(grid):
    state, per_arena, atomic = grid
    _fill(state, np.random.default_rng(7))
    per_arena.rebuild()
    atomic.rebuild()
    for name in ("cell_agent_count", "cell_agent_end", "cell_signal_count", "cell_type_count"):
        assert np.array_equal(getattr(per_arena, name).to_numpy(), getattr(atomic, name).to_numpy()), name
    # Item slots differ (per arena they start at k * I, leaving room for carried items), the
    # items of each cell do not.
    def items(f):
        end, n = f.cell_item_end.to_numpy(), f.cell_type_count.to_numpy().sum(axis=1)
        return [set(f.cell_items.to_numpy()[e - k:e]) for e, k in zip(end, n)]
    assert items(per_arena) == items(atomic)


@pytest.mark.parametrize("r", [0, 1, 2])
def test_pairs_within_range_match_brute_force(grid, r):
    state, field = grid[0], grid[1]
    d = state.dims
    ax, ay, *_ = _fill(state, np.random.default_rng(100 + r))
    field.rebuild()
    arena = np.repeat(np.arange(d.n_arenas), d.agents_per_arena)
    cx = np.floor((ax.astype(np.float64) - X0) / CELL).astype(int)
    cy = np.floor((ay.astype(np.float64) - Y0) / CELL).astype(int)
    expect = 0
    for k in range(d.n_arenas):
        sel = arena == k
        dx = np.abs(cx[sel][:, None] - cx[sel][None, :])
        dy = np.abs(cy[sel][:, None] - cy[sel][None, :])
        near = (dx <= r) & (dy <= r)
        expect += int(near.sum() - sel.sum())
    assert field.count_pairs(r) == expect


def test_neighbour_cell_stays_in_the_arena(grid):
    import taichi as ti

    field = grid[1]
    out = ti.field(ti.i32, 8)

    @ti.kernel
    def probe():
        cpa = NX * NY
        out[0] = field.neighbour_cell(cpa + 0, -1, 0)  # arena 1, cell (0, 0): left is outside
        out[1] = field.neighbour_cell(cpa + 0, 1, 1)
        out[2] = field.neighbour_cell(cpa + NX - 1, 1, 0)  # right edge
        out[3] = field.neighbour_cell(2 * cpa - 1, 0, 1)  # top edge of arena 1
        out[4] = field.neighbour_cell(cpa + 5 * NX + 5, -2, -3)

    probe()
    assert out.to_numpy()[:5].tolist() == [-1, NX * NY + NX + 1, -1, -1, NX * NY + 2 * NX + 3]
