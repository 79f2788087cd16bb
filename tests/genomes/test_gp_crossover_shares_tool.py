"""`tools/gp_crossover_shares.py`: its exact shares agree with plain enumeration of the two rules
on random trees, a small run writes its files, bad input is one line, exit 2, nothing written."""

import importlib.util
import json
from pathlib import Path

import numpy as np

from evorobo.genomes.gp_space import GPConfig, GPSpace
from evorobo.tasks.ant.programs import ANT_PSET

from .test_gp_crossover_points import _exact

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("gp_crossover_shares",
                                              ROOT / "tools" / "gp_crossover_shares.py")
tool = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tool)


def test_shares_agree_with_enumeration():
    space = GPSpace(ANT_PSET, GPConfig(max_depth=6, max_size=60, init_min_depth=1,
                                       init_max_depth=4))
    rng = np.random.default_rng(4)
    pop = space.init_population(60, rng)
    extra = space.from_trees([ANT_PSET.parse(t) for t in
                              ("move", "(progn2 move left)", "(if-food-ahead move right)")])
    pop = space.concat([pop, extra])
    n = len(pop)
    a, b = rng.integers(0, n, 300), rng.integers(0, n, 300)
    a[:3], b[:3] = n - 3, n - 2  # a lone leaf, a tree with no internal node below its root
    root, none = tool.pair_shares(space.arity, pop.code, pop.length, a, b, 0.9)
    trees = [space.tree(pop, i) for i in range(n)]

    def koza_root(t):  # internal drawn (0.9), the root one of the internal nodes; lone leaf: 1
        k = sum(ANT_PSET.arity[x] > 0 for x in t)
        return 0.9 / k if k else 1.0

    want_root = np.mean([koza_root(trees[i]) for i in np.r_[a, b]])
    want_none = np.mean([_exact(ANT_PSET.to_text(trees[i]), ANT_PSET.to_text(trees[j]))
                         .get(None, 0.0) for i, j in zip(a, b)])
    assert abs(root - want_root) < 1e-12 and abs(none - want_none) < 1e-12
    assert none > 0  # the hand-made pairs cross nothing with a positive chance


def test_a_small_run_writes_its_files_and_restores_the_space(tmp_path, capsys):
    from evorobo.genomes import gp_space

    before = gp_space.GPSpace.vary_selected
    out = tmp_path / "o"
    assert tool.main(["--rule", "deap", "--runs", "2", "--population", "20",
                      "--generations", "3", "--out", str(out)]) == 0
    assert gp_space.GPSpace.vary_selected is before
    res = json.loads((out / "shares.json").read_text())
    assert res["rule"] == "deap" and {r["run"] for r in res["rows"]} <= {0, 1}
    assert all(0 <= r["koza_root"] <= 1 and 0 <= r["deap_nothing"] <= 1
               for r in res["rows"] if r["koza_root"] == r["koza_root"])
    assert "DEAP's rule crosses nothing" in (out / "shares.md").read_text()
    assert "run 2/2" in capsys.readouterr().err


def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys):
    for args in (["--rule", "root"], ["--runs", "0"]):
        assert tool.main([*args, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
