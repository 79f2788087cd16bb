"""Non-dominated sorting, crowding distance, NSGA-II's survivors and the hypervolume, against
brute force, hand-computed examples and DEAP (`selNSGA2`, `sortNondominated`, its hypervolume)."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from evorobo.evolve.strategies import pareto


def brute_fronts(f):
    """Peel the non-dominated points off one by one (obviously correct, slow)."""
    left = list(range(len(f)))
    out = []
    while left:
        front = [i for i in left if not any(
            np.all(f[j] <= f[i]) and np.any(f[j] < f[i]) for j in left if j != i)]
        out.append(front)
        left = [i for i in left if i not in front]
    return out


points = st.integers(1, 40).flatmap(lambda n: st.lists(
    st.tuples(*[st.integers(0, 6)] * 3), min_size=n, max_size=n))


@settings(max_examples=60, deadline=None)
@given(points)
def test_fronts_match_brute_force(pts):
    f = np.array(pts, float)
    assert [list(x) for x in pareto.non_dominated_fronts(f)] == brute_fronts(f)


def test_crowding_by_hand():
    f = np.array([[0.0, 4.0], [1.0, 2.0], [2.0, 1.0], [4.0, 0.0]])
    d = pareto.crowding_distance(f)
    assert np.isinf(d[0]) and np.isinf(d[3])
    assert d[1] == pytest.approx((2 - 0) / 4 + (4 - 1) / 4)
    assert d[2] == pytest.approx((4 - 1) / 4 + (2 - 0) / 4)


def test_hypervolume_by_hand():
    f = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [3.5, 3.5]])
    assert pareto.hypervolume(f, [4.0, 4.0]) == pytest.approx(3 + 2 + 1)
    assert pareto.hypervolume(np.array([[5.0, 0.0]]), [4.0, 4.0]) == 0.0
    assert pareto.hypervolume(np.array([[1.0, 1.0, 1.0]]), [2.0, 3.0, 4.0]) == 6.0


def test_hypervolume_3d_against_a_grid_count():
    rng = np.random.default_rng(4)
    f = rng.integers(0, 8, size=(12, 3)).astype(float)
    ref = np.array([8.0, 8.0, 8.0])
    cells = sum(any(np.all(p <= np.array(c)) for p in f)
                for c in itertools.product(range(8), repeat=3))  # unit cells [c, c+1)
    assert pareto.hypervolume(f, ref) == cells


def test_against_deap():
    deap = pytest.importorskip("deap")
    from deap import base, creator, tools
    moocore = pytest.importorskip("moocore")  # DEAP's hypervolume

    if not hasattr(creator, "FitMin2"):
        creator.create("FitMin2", base.Fitness, weights=(-1.0, -1.0))
        creator.create("Ind2", list, fitness=creator.FitMin2)
    rng = np.random.default_rng(7)
    ties = 0
    for _ in range(20):
        f = rng.random((40, 2))
        inds = []
        for i, v in enumerate(f):
            ind = creator.Ind2([i])
            ind.fitness.values = tuple(v)
            inds.append(ind)
        chosen = set(ind[0] for ind in tools.selNSGA2(inds, 20))
        mine = set(pareto.survivors(f, 20).tolist())
        # the same, but for the choice among points of equal crowding distance where the cut
        # falls (DEAP takes them in its front's order, evorobo in index order)
        differ = mine ^ chosen
        if differ:
            front = next(fr for fr in pareto.non_dominated_fronts(f) if differ <= set(fr))
            d = dict(zip(front.tolist(), pareto.crowding_distance(f[front])))
            assert len({d[i] for i in differ}) == 1, (differ, d)
        ties += bool(differ)
        fronts = tools.sortNondominated(inds, len(inds))
        assert [sorted(i[0] for i in fr) for fr in fronts] == [
            x.tolist() for x in pareto.non_dominated_fronts(f)]
        first = f[pareto.non_dominated_fronts(f)[0]]
        assert pareto.hypervolume(first, [1.1, 1.1]) == pytest.approx(
            moocore.hypervolume(first, ref=[1.1, 1.1]), rel=1e-12)
    assert ties < 5  # most cuts are compared exactly
    f3 = rng.random((30, 3))
    assert pareto.hypervolume(f3, [1.0, 1.0, 1.0]) == pytest.approx(
        moocore.hypervolume(f3, ref=[1.0, 1.0, 1.0]), rel=1e-12)
    assert deap is not None


def test_nan_is_worst():
    f = np.array([[np.nan, 0.0], [1.0, 1.0]])
    assert pareto.ranks(f).tolist() == [0, 0]  # nan -> inf: neither dominates
    f = np.array([[np.nan, 2.0], [1.0, 1.0]])
    assert pareto.ranks(f).tolist() == [1, 0]
