"""The kernel against the slow references, exactly, on all trails and several step limits."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from evorobo.tasks.ant.fsm_io import FSM, random_fsm, stack_fsms
from evorobo.tasks.ant.kernel import run_programs, run_tables
from evorobo.tasks.ant.programs import (
    ACTIONS,
    KOZA_SANTAFE,
    OP_MOVE,
    compile_population,
    compile_program,
    parse_program,
)
from evorobo.tasks.ant.trails import Trail, load_trail
from tests.tasks.ant.reference import executed, interpret, step_fsm, tree_of
from tests.tasks.ant.test_programs import programs

TRAILS = {n: load_trail(n) for n in ("santafe", "johnmuir", "losaltos")}
LIMITS = [0, 1, 7, 200, 400, 600]


def _batch(texts):
    codes = [parse_program(t) for t in texts]
    lengths = np.array([len(c) for c in codes])
    out = np.zeros((len(codes), lengths.max()), np.int16)
    for i, c in enumerate(codes):
        out[i, : len(c)] = c
    return out, lengths


def on_program_batches(test):
    """Runs `test(texts, trail_name, limit)` on 60 draws of 1 to 12 random programs (the texts),
    one of the trails and one of the step limits."""
    return given(st.lists(programs(max_leaves=30), min_size=1, max_size=12),
                 st.sampled_from(sorted(TRAILS)), st.sampled_from(LIMITS))(
        settings(max_examples=60, deadline=None,
                 suppress_health_check=[HealthCheck.too_slow])(test))


@pytest.mark.parametrize("limit, food, steps", [(600, 89, 545), (400, 79, 400)])
def test_published_santafe_program(limit, food, steps):
    codes, lengths = _batch([KOZA_SANTAFE])
    f, s = run_programs(codes, lengths, TRAILS["santafe"], limit)
    assert (int(f[0]), int(s[0])) == (food, steps)
    assert interpret(tree_of(KOZA_SANTAFE), TRAILS["santafe"].grid.tolist(), limit) == (food, steps)


@on_program_batches
def test_programs_agree_with_tree_interpreter(texts, trail_name, limit):
    trail = TRAILS[trail_name]
    codes, lengths = _batch(texts)
    food, steps = run_programs(codes, lengths, trail, limit)
    tables, _ = compile_population(codes, lengths)
    grid = trail.grid.tolist()
    want = [interpret(tree_of(t), grid, limit) for t in texts]
    assert list(zip(food.tolist(), steps.tolist())) == want
    # every path gives the same: tables or fused, with or without stopping loops early
    for stop in (True, False):
        for f2, s2 in (run_tables(tables, trail, limit, stop_cycles=stop),
                       run_programs(codes, lengths, trail, limit, stop_cycles=stop)):
            assert np.array_equal(food, f2) and np.array_equal(steps, s2)


@st.composite
def fsms(draw):
    n = draw(st.integers(1, 10))
    action = draw(st.lists(st.lists(st.integers(0, 2), min_size=2, max_size=2), min_size=n,
                           max_size=n))
    nxt = draw(st.lists(st.lists(st.integers(0, n - 1), min_size=2, max_size=2), min_size=n,
                        max_size=n))
    start = draw(st.integers(0, n - 1))
    return FSM(np.array(action, np.int8), np.array(nxt, np.int32), start)


@given(st.lists(fsms(), min_size=1, max_size=12), st.sampled_from(sorted(TRAILS)),
       st.sampled_from(LIMITS))
@settings(max_examples=60, deadline=None)
def test_fsms_agree_with_stepper(machines, trail_name, limit):
    trail = TRAILS[trail_name]
    tables, starts = stack_fsms(machines)
    food, steps = run_tables(tables, trail, limit, starts)
    food2, steps2 = run_tables(tables, trail, limit, starts, stop_cycles=False)
    assert np.array_equal(food, food2) and np.array_equal(steps, steps2)
    grid = trail.grid.tolist()
    for f, s, m in zip(food.tolist(), steps.tolist(), machines):
        names = [[ACTIONS[a] for a in row] for row in m.action.tolist()]
        assert (f, s) == step_fsm(names, m.next.tolist(), m.start, grid, limit)


@given(
    st.integers(1, 6), st.integers(1, 6), st.data(), st.lists(programs(20), min_size=1,
                                                              max_size=5)
)
@settings(max_examples=40, deadline=None)
def test_small_toroidal_trails_including_food_at_start(h, w, data, texts):
    cells = data.draw(st.lists(st.booleans(), min_size=h * w, max_size=h * w))
    if not any(cells):
        cells[-1] = True
    grid = np.array(cells, np.uint8).reshape(h, w)
    trail = Trail("tiny", grid)
    codes, lengths = _batch(texts)
    food, steps = run_programs(codes, lengths, trail, 50)
    want = [interpret(tree_of(t), grid.tolist(), 50) for t in texts]
    assert list(zip(food.tolist(), steps.tolist())) == want


def test_result_does_not_depend_on_thread_count_or_batch_layout():
    import numba

    rng = np.random.default_rng(5)
    machines = [random_fsm(int(rng.integers(1, 9)), rng) for _ in range(700)]
    tables, starts = stack_fsms(machines)
    trail = TRAILS["santafe"]
    base = run_tables(tables, trail, 600, starts)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = run_tables(tables, trail, 600, starts)
    finally:
        numba.set_num_threads(old)
    perm = rng.permutation(len(machines))
    shuffled = run_tables(tables[perm], trail, 600, starts[perm])
    for a, b in zip(base, one):
        assert np.array_equal(a, b)
    assert np.array_equal(base[0][perm], shuffled[0])
    # one at a time gives the same as the whole batch
    for i in range(0, 700, 97):
        f, s = run_tables(tables[i : i + 1], trail, 600, starts[i : i + 1])
        assert (f[0], s[0]) == (base[0][i], base[1][i])


def test_stops_when_all_food_is_eaten():
    grid = np.zeros((1, 5), np.uint8)
    grid[0, 1] = 1
    f, s = run_programs(*_batch(["move"]), Trail("one", grid), 100)
    assert (f[0], s[0]) == (1, 1)


def test_bad_batches_rejected_not_crashing():
    codes, lengths = _batch(["move", "(progn2 move left)"])
    with pytest.raises(ValueError, match="lengths"):
        run_programs(codes, lengths + 1, TRAILS["santafe"], 10)
    with pytest.raises(ValueError, match="not a complete tree"):
        run_programs(codes, np.array([1, 2]), TRAILS["santafe"], 10)  # progn2 missing an arg
    with pytest.raises(ValueError, match="not a complete tree"):
        compile_population(codes, np.array([1, 2]))
    bad = codes.copy()
    bad[0, 0] = 99
    with pytest.raises(ValueError, match="opcode"):
        run_programs(bad, lengths, TRAILS["santafe"], 10)
    bad[0, 0] = -1  # negative opcodes too (the compiler reads them as unsigned)
    with pytest.raises(ValueError, match="opcode"):
        run_programs(bad, lengths, TRAILS["santafe"], 10)
    with pytest.raises(ValueError, match="opcode"):
        compile_population(bad, lengths)
    with pytest.raises(ValueError, match="opcode"):
        compile_program(np.array([1, 3, 6], np.int16))  # (progn2 move <7th primitive>)
    # the parallel path (more than one chunk), the bad program in the last chunk
    many = np.repeat(codes, 100, axis=0)
    many[-1, 1] = 6
    with pytest.raises(ValueError, match="opcode"):
        run_programs(many, np.repeat(lengths, 100), TRAILS["santafe"], 10)


def test_trace_agrees_with_kernel():
    from evorobo.tasks.ant.trace import trace_program

    code = parse_program(KOZA_SANTAFE)
    tr = trace_program(code, TRAILS["santafe"], 600)
    assert tr["eaten"][-1] == 89 and len(tr["row"]) == 546
    tr = trace_program(code, TRAILS["santafe"], 400)
    assert tr["eaten"][-1] == 79


def test_loop_detection_saves_work_and_changes_nothing():
    from evorobo.bench.ant import random_programs

    codes, lengths = random_programs(400, 7)
    trail = TRAILS["santafe"]
    fast, slow = {}, {}
    a = run_programs(codes, lengths, trail, 600, stats=fast)
    b = run_programs(codes, lengths, trail, 600, stop_cycles=False, stats=slow)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert slow["simulated_steps"] == int(b[1].sum())  # without it, every step is simulated
    assert fast["simulated_steps"] < 0.8 * slow["simulated_steps"]
    # a spinning ant (left forever) is caught within a few blocks
    spin = {}
    run_programs(*_batch(["left"]), trail, 600, stats=spin)
    assert spin["simulated_steps"] <= 64


@on_program_batches
def test_marks_are_the_leaves_the_interpreter_runs(texts, trail_name, limit):
    """The leaves that acted: a child that differs from its parent only in a subtree with no
    marked leaf runs the same (GPSpace reuses the score)."""
    trail = TRAILS[trail_name]
    codes, lengths = _batch(texts)
    for stop in (True, False):  # loops stopped early mark what the whole run would
        marks = np.zeros(codes.shape, np.uint8)
        food, _ = run_programs(codes, lengths, trail, limit, stop_cycles=stop, marks=marks)
        for i, t in enumerate(texts):
            leaves = {k for k in range(lengths[i]) if codes[i, k] >= OP_MOVE}
            want = executed(tree_of(t), trail.grid.tolist(), limit) & leaves
            assert set(np.flatnonzero(marks[i]).tolist()) == want, (t, limit)
    assert np.array_equal(food, run_programs(codes, lengths, trail, limit)[0])


def test_marks_of_a_big_batch_match_the_chunked_kernel():
    from evorobo.bench.ant import random_programs

    codes, lengths = random_programs(300, 3)
    trail = TRAILS["santafe"]
    marks = np.zeros(codes.shape, np.uint8)
    run_programs(codes, lengths, trail, 400, marks=marks)  # several chunks, in parallel
    for i in range(0, 300, 37):
        one = np.zeros((1, codes.shape[1]), np.uint8)
        run_programs(codes[i:i + 1], lengths[i:i + 1], trail, 400, marks=one)
        assert np.array_equal(one[0], marks[i])
