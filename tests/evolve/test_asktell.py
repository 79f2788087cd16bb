"""Ask/tell and what plugs into it: the loop split into ask and tell gives the records of step,
the replacement schemes against tiny hand-computed examples, operators of one's own (and the
one-line errors of bad ones), NaN and infinite scores, and a fitness that raises."""

import numpy as np
import pytest

from evorobo.errors import UserError
from evorobo.evolve import loop
from evorobo.evolve.evaluation import EvaluationError, evaluate, pieces
from evorobo.evolve.loop import EvolutionParams
from evorobo.evolve.problem import Evaluation, Problem
from evorobo.genomes.vector_space import VecPop, VectorSpace
from evorobo.tasks.resolve import resolve_config, run_full, run_segment

OPS = "tests.evolve.ops"


def line(n=1, maximize=True, deterministic=True):
    """x in [0, 100]^n, fitness x[0] (the genome's first value)."""
    space = VectorSpace(np.zeros(n), np.full(n, 100.0))

    def evaluate(pop, generation, seed):
        return Evaluation(pop.x[:, 0].copy())

    return Problem(space, evaluate, maximize=maximize, deterministic=deterministic,
                   split="genome")


def state_of(values, problem):
    x = np.asarray(values, float)[:, None]
    fit = x[:, 0].copy()
    return loop.RunState(VecPop(x), fit, np.zeros(len(x), bool), 0, len(x), float(fit.max()),
                         None, "", None, False, np.random.default_rng(0))


def params(**kw):
    base = dict(population=4, generations=5, selection=f"{OPS}:in_order", crossover=0.0,
                mutation=1.0, mutation_op=f"{OPS}:plus_ten")
    return EvolutionParams(**{**base, **kw})


def one_generation(p, parents=(1, 5, 3, 2), maximize=True):
    prob = line(maximize=maximize)
    state, _ = loop.step(prob, p, state_of(parents, prob))
    return state.pop.x[:, 0].tolist(), state.fitness.tolist()


@pytest.mark.parametrize("scheme, lam, expect", [
    # children of parents 0, 1, ... in order, each parent + 10
    ("generational", None, [11, 15, 13, 12]),
    # (mu + lambda): children 11, 15; the best 4 of 1 5 3 2 11 15, in their order
    ("plus", 2, [5, 3, 11, 15]),
    # (mu, lambda): children 11 15 13 12 11 15; the best 4 (ties: the earlier), in their order
    ("comma", 6, [15, 13, 12, 15]),
    # steady-state: child 11 replaces the worst parent (1)
    ("steady-state", None, [11, 5, 3, 2]),
    # two children replace the two worst (1, then 2), in that order
    ("steady-state", 2, [11, 5, 3, 15]),
])
def test_replacement_schemes_by_hand(scheme, lam, expect):
    x, fit = one_generation(params(replacement=scheme, offspring=lam))
    assert x == expect and fit == expect


def test_plus_when_minimising_keeps_the_smallest():
    # children 11 and 15 of parents 1 and 5; the smallest 4 of 1 5 3 2 11 15
    x, _ = one_generation(params(replacement="plus", offspring=2), maximize=False)
    assert x == [1, 5, 3, 2]
    # children 60 and 15 of parents 50 and 5; the smallest 4 of 50 5 3 60 60 15
    x, _ = one_generation(params(replacement="plus", offspring=2), parents=(50, 5, 3, 60),
                          maximize=False)
    assert x == [50, 5, 3, 15]


def test_elitism_and_generational_by_hand():
    # the best parent (5) is kept in front; the other three are children of parents 0, 1, 2
    x, _ = one_generation(params(elitism=1))
    assert x == [5, 11, 15, 13]


def test_user_crossover_swaps_pairs():
    p = params(crossover=1.0, mutation=0.0, mutation_op="", crossover_op=f"{OPS}:swap")
    x, _ = one_generation(p, parents=(1, 5, 3, 2))
    assert x == [5, 1, 2, 3]


def test_user_selection_drives_a_run_and_improves():
    cfg = resolve_config({"experiment": {"name": "u", "seed": 3},
                          "task": {"kind": "tests.evolve.fitness:line"},
                          "evolution": {"population": 10, "generations": 6, "crossover": 0.0,
                                        "mutation": 1.0, "selection": f"{OPS}:best_only",
                                        "mutation_op": f"{OPS}:plus_ten"}})
    out = run_full(cfg, 0)
    bests = [g["best"] for g in out["generations"]]
    assert bests[1:] == [min(100.0, bests[0] + 10 * k) for k in range(1, 6)]


@pytest.mark.parametrize("evolution, message", [
    ({"replacement": "comma", "offspring": 3},
     r"^evolution\.offspring: replacement \"comma\" keeps the best evolution\.population \(4\) "
     r"of the children, so it needs offspring >= population; found 3$"),
    ({"replacement": "steady-state", "offspring": 5},
     r"^evolution\.offspring: steady-state children replace as many parents"),
    ({"offspring": 6}, r"^evolution\.offspring: the generational scheme makes"),
    ({"replacement": "plus", "elitism": 1}, r"^evolution\.elitism: only with replacement"),
    ({"replacement": "sideways"}, r"^evolution\.replacement: must be one of generational, plus"),
    ({"selection": "tourney"}, r"^evolution\.selection: must be one of tournament, .* or a "
                               r"dotted path"),
    ({"selection": "no_such_pkg_xyz.ops:f"},
     r"^evolution\.selection: cannot import 'no_such_pkg_xyz\.ops'"),
    ({"selection": f"{OPS}:missing"}, r"^evolution\.selection: module 'tests\.evolve\.ops' has "
                                      r"no 'missing'"),
    ({"selection": f"{OPS}:two_args"},
     r"^evolution\.selection: 'tests\.evolve\.ops:two_args' takes \(fitness, n\), but selection "
     r"functions are called as f\(fitness, n, maximize, rng\)$"),
    ({"mutation_op": f"{OPS}:swap"}, r"^evolution\.mutation_op: .* takes \(a, b, rng\)"),
    ({"crossover_op": f"{OPS}:NOT_A_FUNCTION"}, r"^evolution\.crossover_op: .* is not a "
                                                r"function$"),
    ({"non_finite": "ignore"}, r"^evolution\.non_finite: must be one of worst, error"),
])
def test_bad_evolution_keys_are_one_line(evolution, message):
    with pytest.raises(UserError, match=message):
        resolve_config({"task": {"kind": "ant"},
                        "evolution": {"population": 4, "tournament_size": 2, **evolution}})


def test_operators_that_return_garbage_are_one_line():
    prob = line()
    with pytest.raises(UserError, match=r"^evolution\.selection: .*bad_indices' must return 4 "
                                        r"integer indices in 0\.\.3"):
        loop.step(prob, params(selection=f"{OPS}:bad_indices"), state_of((1, 2, 3, 4), prob))
    with pytest.raises(UserError, match=r"^evolution\.crossover_op: .*one_child' must return two "
                                        r"genomes"):
        loop.step(prob, params(crossover=1.0, mutation=0.0, mutation_op="",
                               crossover_op=f"{OPS}:one_child"), state_of((1, 2, 3, 4), prob))


def test_ask_tell_outside_the_loop_equals_step():
    prob = line(n=3, deterministic=False)
    p = EvolutionParams(population=12, generations=8, crossover=0.5, mutation=0.4)
    ref_state, rec = loop.init(prob, p, np.random.default_rng(5))
    ref = [rec]
    while not ref_state.finished:
        ref_state, rec = loop.step(prob, p, ref_state)
        ref.append(rec)
    asked = loop.start(prob, p, np.random.default_rng(5))
    got = []
    while True:
        scores = [float(g[0]) for g in asked.pop.x]  # "outside": a plain Python loop
        state, rec = loop.tell(prob, p, asked, scores)
        got.append(rec)
        if state.finished:
            break
        asked = loop.ask(prob, p, state)
    assert got == ref


def test_tell_checks_the_number_of_scores():
    prob = line()
    asked = loop.start(prob, params(), np.random.default_rng(0))
    with pytest.raises(UserError, match=r"^tell: expected 4 scores"):
        loop.tell(prob, params(), asked, [1.0, 2.0])


def nan_problem(values):
    space = VectorSpace(np.zeros(1), np.ones(1))

    def evaluate(pop, generation, seed):
        f = pop.x[:, 0].copy()
        f[: len(values)] = values
        return Evaluation(f)

    return Problem(space, evaluate, maximize=True)


def test_non_finite_scores_are_worst_and_counted():
    prob = nan_problem([np.inf, np.nan, -np.inf])
    p = EvolutionParams(population=6, generations=3, crossover=0.0, mutation=1.0,
                        tournament_size=2)
    state, rec = loop.init(prob, p, np.random.default_rng(1))
    assert rec["non_finite"] == 3 and state.non_finite == 3
    assert np.isnan(state.fitness[:3]).all() and np.isfinite(rec["best"]) and rec["best"] < 1
    state, rec = loop.step(prob, p, state)
    assert state.non_finite == 6
    ck = loop.to_checkpoint(prob, state)
    assert ck["meta"]["non_finite"] == 6
    assert loop.from_checkpoint(prob, ck).non_finite == 6
    # none: the checkpoint is as it always was
    clean = line()
    s, _ = loop.init(clean, p, np.random.default_rng(1))
    assert "non_finite" not in loop.to_checkpoint(clean, s)["meta"]


def test_non_finite_as_error_names_the_genome():
    prob = nan_problem([0.5, np.nan])
    p = EvolutionParams(population=6, generations=3, non_finite="error", tournament_size=2)
    with pytest.raises(EvaluationError, match=r"^generation 0, genome \[0\.\d+\]: the fitness "
                                              r"is nan \(evolution\.non_finite = \"error\"\)$"):
        loop.init(prob, p, np.random.default_rng(1))


def test_a_batch_evaluator_that_raises_is_traced_to_its_genome():
    space = VectorSpace(np.zeros(2), np.ones(2))

    def evaluate(pop, generation, seed):
        if (pop.x[:, 0] > 0.8).any():
            raise ZeroDivisionError("too far")
        return Evaluation(pop.x.sum(axis=1))

    prob = Problem(space, evaluate, split="genome")
    pop = VecPop(np.array([[0.1, 0.2], [0.3, 0.1], [0.9, 0.5], [0.2, 0.2]]))
    from evorobo.evolve.evaluation import score

    with pytest.raises(EvaluationError) as err:
        score(prob, pop, 7, 0)
    e = err.value
    assert e.generation == 7 and e.genome == "[0.9, 0.5]"
    assert str(e) == "generation 7, genome [0.9, 0.5]: the fitness raised ZeroDivisionError: " \
                     "too far"
    assert "ZeroDivisionError: too far" in e.traceback and "in evaluate" in e.traceback
    import pickle

    back = pickle.loads(pickle.dumps(e))  # it crosses process boundaries
    assert (back.generation, back.genome, back.what) == (e.generation, e.genome, e.what)


def test_pieces_cover_the_batch():
    assert pieces(7, 3) == [(0, 2), (2, 4), (4, 7)]
    assert pieces(2, 5) == [(0, 1), (1, 2)]
    for n in range(1, 30):
        for k in range(1, 8):
            ps = pieces(n, k)
            assert ps[0][0] == 0 and ps[-1][1] == n and all(a < b for a, b in ps)
            assert all(p[1] == q[0] for p, q in zip(ps, ps[1:]))


class InProcessChunks:
    """A ChunkMap scoring each chunk here, in a fresh Problem (as a worker would)."""

    def __init__(self, config, k):
        self.config, self.pieces, self.calls = config, k, []

    def map(self, pops, generation, seed, indices):
        from evorobo.tasks import resolve

        self.calls.append([len(i) for i in indices])
        resolve._PROBLEMS.clear()  # a worker builds its own
        return [resolve.evaluate_chunk(self.config, p, generation, seed, i)
                for p, i in zip(pops, indices)]


CONFIGS = {
    "ant-gp": {"task": {"kind": "ant", "steps": 200}, "genome": {"kind": "gp"},
               "evolution": {"population": 40, "generations": 4, "stop_at_success": False}},
    "ant-fsm": {"task": {"kind": "ant"}, "genome": {"kind": "fsm", "states": 4},
                "evolution": {"population": 30, "generations": 3}},
    "pursuit": {"task": {"kind": "pursuit", "trials": 1, "t_min": 2.0, "t_max": 3.0,
                         "gp_noise": 0.5},
                "evolution": {"population": 12, "generations": 3, "selection": "truncation",
                              "selection_ratio": 0.5, "elitism": 1}},
    # the Messy GA's competitive template learns from the whole generation (Problem.observe)
    "modular": {"task": {"kind": "modular", "duration": 0.6, "settle": 0.1, "max_modules": 4,
                         "cache_size": 0},
                "genome": {"kind": "messy"},
                "evolution": {"population": 8, "generations": 3, "tournament_size": 3}},
    # with its episode cache, the loop's process scores each body key once (Problem.key)
    "modular-keyed": {"task": {"kind": "modular", "duration": 0.6, "settle": 0.1,
                               "max_modules": 4},
                      "genome": {"kind": "messy"},
                      "evolution": {"population": 8, "generations": 3, "tournament_size": 3,
                                    "mutation": 0.05, "crossover": 0.5}},
    "function": {"task": {"kind": "tests.evolve.fitness:line"},
                 "evolution": {"population": 9, "generations": 3, "crossover": 0.4,
                               "mutation": 0.5, "tournament_size": 3}},
}


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_any_number_of_chunks_gives_the_same_run(name):
    cfg = resolve_config({"experiment": {"name": name, "seed": 11}, **CONFIGS[name]})
    ref = run_segment(cfg, 1, None, 100)
    for k in (2, 3):
        chunks = InProcessChunks(cfg, k)
        got = run_segment(cfg, 1, None, 100, chunks)
        assert got["generations"] == ref["generations"], (name, k)
        assert got["final"] == ref["final"]
        # (a keyed problem, the modular one, sends only genomes it has not scored yet)
        assert all(1 <= len(c) <= k for c in chunks.calls) and len(chunks.calls) >= 2
        assert any(len(c) == k for c in chunks.calls)


def test_a_task_that_cannot_split_is_scored_whole():
    calls = []
    prob = line()
    prob.split = None
    chunks = InProcessChunks({}, 3)
    pop = VecPop(np.arange(6.0)[:, None])
    fit, _, _ = evaluate(prob, pop, 0, 0, chunks)
    assert fit.tolist() == list(range(6)) and chunks.calls == calls
