"""The landscape: table enumeration and the mirror merge, CMA-ES (pycma) on hand-made
tables whose optimum is known, the chapter's constrained parametrisations, a tiny landscape end
to end, and the command's bad input."""

import json
import math

import numpy as np
import pytest

from evorobo.errors import UserError
from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW, Arena
from evorobo_studies.symmetry.analysis.robot import action_at
from evorobo_studies.symmetry.landscape import analysis as ls
from evorobo_studies.symmetry.landscape import summary as lsum
from evorobo_studies.symmetry.landscape import tables as lt

pytest.importorskip("cma")


def test_all_625_tables_fall_into_335_mirror_classes():
    tables = lt.all_tables()
    assert tables.shape == (625, 4)
    assert len({tuple(t) for t in tables}) == 625
    classes = lt.table_classes()
    assert len(classes) == 335
    members = [t for c in classes for t in c.members]
    assert sorted(members) == sorted(tuple(int(a) for a in t) for t in tables)  # each once
    assert sum(len(c.members) == 1 for c in classes) == 45  # 3 x 3 x 5 own mirrors
    for c in classes:
        assert c.rep in c.members
        assert all(lt.mirror_table(lt.mirror_table(t)) == t for t in c.members)
        assert set(c.members) == {c.rep, lt.mirror_table(c.rep)}
        assert c.sensors == lt.sensors_of(c.rep) and "R" not in c.sensors.replace("LR", "")
    by_sensors = {s: sum(c.sensors == s for c in classes) for s in ("LR", "L", "")}
    assert by_sensors == {"LR": 311, "L": 20, "": 4}  # 20 = (25 - 5) one-sensor pairs
    # the chapter's Table 4 and the docs' best Case B elite are one class
    t4 = (2, 3, 0, 1)  # 00 TURN_R, 01 MOVE_B, 10 MOVE_F, 11 TURN_L
    assert lt.mirror_table(t4) == (1, 0, 3, 2)


def test_a_mirrored_robot_acts_as_the_mirror_image():
    # the merge's premise, exactly: the mirrored table on the mirrored body takes the mirrored
    # action wherever the mirrored target is (then fitness is equal in distribution)
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-2, 2, 4000), rng.uniform(-2, 2, 4000)
    for _ in range(20):
        t = tuple(int(a) for a in rng.integers(0, 5, 4))
        m = rng.uniform(MORPH_LOW, MORPH_HIGH)
        for axis in ("radial", "heading"):
            a = action_at(t, m, x, y, sensor_axis=axis)
            b = action_at(lt.mirror_table(t), lt.mirror_morph(m), x, -y, sensor_axis=axis)
            np.testing.assert_array_equal(a, lt.MIRROR_ACTION[b])


def test_parametrisations_stay_in_range():
    rng = np.random.default_rng(0)
    for x in rng.random((500, 6)):
        m = lt.morph_of(x, "LR")
        assert np.all(m >= MORPH_LOW) and np.all(m <= MORPH_HIGH)
        np.testing.assert_allclose(lt.x_of(m, "LR"), x)
        m3 = lt.morph_of(x[:3], "L")
        assert m3[4] == 0.0  # R off
        for axis in ("radial", "heading"):
            c = lt.type_i_morph(x[:3], axis)
            assert np.all(c >= MORPH_LOW) and np.all(c <= MORPH_HIGH)
            view = c[0] + c[2] if axis == "radial" else c[2]
            assert -35.0 - 1e-9 <= view <= -25.0 + 1e-9  # 30 +- 5 deg to the right
    assert lt.parse_table("00:TURN_R,01:TURN_L,10:MOVE_F,11:MOVE_B") == (2, 1, 0, 3)
    assert lt.parse_table("TURN_R,TURN_L,MOVE_F,MOVE_B") == (2, 1, 0, 3)
    for bad in ("00:TURN_R", "00:JUMP,01:STOP,10:STOP,11:STOP", "nonsense"):
        with pytest.raises(UserError, match="bad table"):
            lt.parse_table(bad)


def _bowl(targets: dict, noise: float = 0.02):
    """A hand-made 'arena': fitness is the squared distance (in [0, 1] units) of the morphology
    from the table's known optimum, plus trial noise that candidates of one call share (common
    random numbers) and a little of their own."""
    def measure(tables, morphs, seed, trials):
        if len(tables) == 0:
            return np.zeros((0, trials))
        rng = np.random.default_rng(seed % 2**32)
        common = rng.normal(0, noise, trials)
        out = np.empty((len(tables), trials))
        for i, (t, m) in enumerate(zip(tables, morphs)):
            d = (np.asarray(m) - targets[tuple(int(a) for a in t)]) / (MORPH_HIGH - MORPH_LOW)
            out[i] = float(np.sum(d * d)) + common + rng.normal(0, noise / 4, trials)
        return out
    return measure


def test_cma_es_finds_the_known_optimum_of_hand_made_tables():
    inner = np.array([30.0, 20.0, -40.0, 60.0, 10.0, 25.0])
    edge = np.array([90.0, 0.0, -90.0, 0.0, 50.0, 90.0])  # every gene on a bound
    one = np.array([45.0, 5.0, 80.0, 0.0, 0.0, 0.0])  # L only, R off
    targets = {(0, 1, 2, 3): inner, (3, 2, 1, 0): edge, (0, 0, 1, 1): one}
    searches = [
        ls.Search((0, 1, 2, 3), lambda x: lt.morph_of(x, "LR"), 6, 1500, 3, seed=1),
        ls.Search((3, 2, 1, 0), lambda x: lt.morph_of(x, "LR"), 6, 1500, 3, seed=2),
        ls.Search((0, 0, 1, 1), lambda x: lt.morph_of(x, "L"), 3, 600, 3, seed=3,
                  per_run=200),
    ]
    calls = []
    ls.run_searches(searches, _bowl(targets), 4, seed=9,
                    progress=lambda *a: calls.append(a), stage="test")
    assert calls and calls[-1][1] == calls[-1][2]  # progress reaches its total
    for s in searches:
        assert s.done and s.used <= s.evals + 2 * s.popsize
        want = targets[tuple(int(a) for a in s.table)]
        best = min(s.cands, key=lambda m: np.sum(((m - want) / (MORPH_HIGH - MORPH_LOW)) ** 2))
        err = np.abs(best - want) / (MORPH_HIGH - MORPH_LOW)
        assert err.max() < 0.05, (s.table, best)
        assert all(np.all(c >= MORPH_LOW) and np.all(c <= MORPH_HIGH) for c in s.cands)
    assert searches[2].runs > 1  # its per-run budget forced IPOP restarts
    # the same seeds give the same searches
    again = [ls.Search((0, 1, 2, 3), lambda x: lt.morph_of(x, "LR"), 6, 300, 1, seed=1)]
    twice = [ls.Search((0, 1, 2, 3), lambda x: lt.morph_of(x, "LR"), 6, 300, 1, seed=1)]
    ls.run_searches(again, _bowl(targets), 4, seed=9)
    ls.run_searches(twice, _bowl(targets), 4, seed=9)
    np.testing.assert_array_equal(np.array(again[0].cands), np.array(twice[0].cands))


def test_infeasible_candidates_get_the_penalty_and_are_not_simulated():
    target = np.array([80.0, 40.0, 60.0, 80.0, 40.0, 60.0])  # outside the feasible region
    seen = []

    def measure(tables, morphs, seed, trials):
        seen.extend(np.asarray(morphs)[:, 0])
        return _bowl({(0, 1, 2, 3): target})(tables, morphs, seed, trials)

    s = ls.Search((0, 1, 2, 3), lambda x: lt.morph_of(x, "LR"), 6, 600, 2, seed=4,
                  starts=[np.full(6, 0.2)], feasible=lambda m: (m[0] <= 50.0, m[0] / 90.0))
    ls.run_searches([s], measure, 3, seed=1)
    assert seen and max(seen) <= 50.0  # nothing infeasible reached the simulator
    best = min((c for c in s.cands if c[0] <= 50.0), key=lambda m: abs(m[0] - 50.0))
    assert best[0] == pytest.approx(50.0, abs=3.0)  # pressed against the constraint


def test_type_ii_feasibility_is_the_actual_cross_point_angle():
    t4 = (2, 3, 0, 1)
    ok, _ = lt.type_ii_feasible(t4, [60, 41, -38, 41, 14, -58], "radial")  # theta_cpa 5.9
    assert ok
    ok, excess = lt.type_ii_feasible(t4, [12, 19, -29, 79, 21, -75], "radial")  # -21.6 deg
    assert not ok and excess == pytest.approx((21.6 - 10.0) / 90.0, abs=1e-3)
    ok, excess = lt.type_ii_feasible(t4, [10, 5, 80, 10, 5, 80], "radial")  # no cross point
    assert not ok and excess == 2.0


def test_a_tiny_landscape_end_to_end():
    arena = Arena("A", t_min=8.0, t_max=8.0)
    budget = ls.Budget(samples=4, sample_trials=1, screen_evals=8, screen_starts=1,
                       screen_trials=1, refine_top=2, refine_samples=8, refine_evals=16,
                       refine_trials=1, restarts=1, select_trials=2, validate_trials=3,
                       classify_trials=1)
    stages = set()
    res = ls.landscape(arena, budget, lambda stage, d, t: stages.add(stage))
    assert stages >= {"sample", "screen", "refine", "validate"}
    assert res["classes"] == 335 and len(res["tables"]) == 335
    fits = [e["fitness"] for e in res["tables"]]
    assert fits == sorted(fits) and res["optimum"] == res["tables"][0]
    assert [e["rank"] for e in res["tables"]] == list(range(335))
    for e in res["tables"]:
        assert set(e["table"]) == {"00", "01", "10", "11"} and len(e["morph"]) == 6
        assert e["ci"][0] <= e["fitness"] <= e["ci"][1]
        assert e["type"] in lt.CLASS_NAMES and e["trials"] == 3
    assert sum(e["refined"] for e in res["tables"]) == 2
    assert set(res["class_optima"]) <= set(lt.CLASS_NAMES)
    robot = res["chapter_robot"]
    assert robot["tree"] == lt.TYPE_I_TREE
    c = robot["constrained"]["morph"]
    assert -35.0 - 1e-3 <= c[0] + c[2] <= -25.0 + 1e-3
    assert robot["free"]["fitness"] <= robot["constrained"]["fitness"] + 1e-9 or \
        robot["free"]["morph"] != robot["constrained"]["morph"]
    assert res["model"] == {"case": "A", "sensor_axis": "radial", "target": "two-wheeled",
                            "integrator": "exact", "dt": 0.05, "turn": "spin",
                            "backward_speed": 1.0, "stop": "coast"}
    # a measurement does not depend on the batch it is made in
    e = res["tables"][5]
    t = lt.parse_table(",".join(e["table"][s] for s in lt.STATES))
    again = ls.validate([(t, np.array(e["morph"]))], arena, budget)[0]
    assert again["fitness"] == pytest.approx(e["fitness"], rel=1e-6)
    json.dumps(res, default=float)  # it is JSON


def test_interval_is_the_normal_one():
    f = np.array([1.0, 2.0, 3.0, 4.0])
    m, ci, sd = lsum.interval(f)
    assert m == 2.5 and sd == pytest.approx(np.std(f, ddof=1))
    assert ci[1] - m == pytest.approx(1.96 * sd / 2)


def _cli(capsys, *args):
    from evorobo.cli import main

    try:
        code = main(["pursuit", "landscape", *args])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("args,msg", [
    (["--case", "C"], "--case: unknown case"),
    (["--case", "A,A"], "--case"),
    (["--turn", "sideways"], "--turn: must be one of"),
    (["--stop", "skid"], "--stop: must be one of"),
    (["--backward-speed", "1.5"], "--backward-speed"),
    (["--target", "fly"], "--target: must be one of"),
    (["--budget", "0"], "--budget: must be > 0"),
    (["--budget", "-2"], "--budget: must be > 0"),
    (["--budget", "nan"], "--budget: expected a finite number"),
    (["--popsize", "1"], "at least 2 points"),
    (["--validate-trials", "50"], "--validate-trials"),
    (["--dt", "0.03"], "divide"),
    (["--elites", "/nonexistent/summary.json"], "--elites"),
])
def test_landscape_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, args, msg):
    out = tmp_path / "out"
    code, err = _cli(capsys, *args, "--out", str(out))
    assert code == 2, err
    assert msg in err and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    assert not out.exists()


def test_landscape_needs_an_out_folder_that_is_one(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    code, err = _cli(capsys, "--out", str(f))
    assert code == 2 and "not a folder" in err
    assert f.read_text() == "x"


def test_a_missing_pycma_is_one_line(monkeypatch, tmp_path, capsys):
    import builtins

    real = builtins.__import__

    def no_cma(name, *a, **kw):
        if name == "cma":
            raise ModuleNotFoundError("No module named 'cma'", name="cma")
        return real(name, *a, **kw)

    monkeypatch.setattr(builtins, "__import__", no_cma)
    code, err = _cli(capsys, "--case", "A", "--out", str(tmp_path / "o"))
    assert code == 2 and "pycma" in err and "evorobo[cmaes]" in err
    assert not (tmp_path / "o").exists()


def test_the_budget_scales():
    b = ls.Budget().scaled(0.5)
    assert b.screen_evals == ls.Budget().screen_evals // 2
    assert b.refine_evals == ls.Budget().refine_evals // 2
    with pytest.raises(UserError):
        ls.Budget().scaled(0)
    with pytest.raises(UserError):
        ls.Budget().scaled(math.inf)
    with pytest.raises(UserError, match="at least 1"):
        ls.Budget(refine_evals=0).check()


def test_the_chapter_constraints():
    t3, t4 = ls.chapter_table("A"), ls.chapter_table("B")
    assert t3 == (1, 1, 0, 0) and t4 == (2, 3, 0, 1)
    assert lt.keeps_constraint("A", t3, [40, 10, -70, 0, 0, 0], "radial")  # axis -30
    assert not lt.keeps_constraint("A", t3, [40, 10, -50, 0, 0, 0], "radial")  # axis -10
    assert lt.keeps_constraint("A", t3, [40, 10, -30, 0, 0, 0], "heading")
    assert lt.keeps_constraint("B", t4, [60, 41, -38, 41, 14, -58], "radial")
    assert not lt.keeps_constraint("B", t4, [12, 19, -29, 79, 21, -75], "radial")


def test_the_command_writes_its_files_whole(tmp_path, capsys, monkeypatch):
    real = ls.landscape
    tiny = ls.Budget(samples=2, sample_trials=1, screen_evals=4, screen_starts=1,
                     screen_trials=1, refine_top=1, refine_samples=4, refine_evals=8,
                     refine_trials=1, restarts=0, select_trials=1, validate_trials=2,
                     classify_trials=1)
    monkeypatch.setattr(ls, "landscape", lambda arena, budget, progress: real(
        arena.with_(t_min=5.0, t_max=5.0), tiny, progress))
    from evorobo.cli import main

    out = tmp_path / "ls"
    assert main(["pursuit", "landscape", "--case", "B", "--out", str(out), "--json"]) == 0
    cap = capsys.readouterr()
    res = json.loads(cap.out)
    assert set(res) >= {"optimum", "class_optima", "chapter_robot", "tables", "model"}
    assert set(res["optimum"]) >= {"fitness", "ci", "table", "morph", "type"}
    assert "landscape case B" in cap.err  # progress on stderr
    assert sorted(p.name for p in out.iterdir()) == ["landscape.md", "landscape.png",
                                                     "landscape_B.json"]
    assert json.loads((out / "landscape_B.json").read_text())["optimum"] == res["optimum"]
    assert (out / "landscape.png").read_bytes()[:4] == b"\x89PNG"
