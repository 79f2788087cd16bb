"""Model or search: the find rule, the runs' find rate and Koza's effort, the motor-reading
evidence rule, the stored landscape, and the new search variants' names and configs (the causes
of the verdicts: test_causes.py)."""

import json
import math

import numpy as np
import pytest

from evorobo.runs.encoding import config_hash
from evorobo.tasks.resolve import resolve_config
from evorobo_studies import symmetry
from evorobo_studies.symmetry.search import analysis as ss
from evorobo_studies.symmetry.variants import analysis as sv


def test_the_find_rule_is_15_percent_of_the_optimum():
    assert ss.finds(0.2299, 0.2) and ss.finds(0.1, 0.1) and ss.finds(0.05, 0.1)
    assert ss.finds(0.1149999, 0.1)
    assert not ss.finds(0.1151, 0.1)
    assert not ss.finds(math.nan, 0.1) and not ss.finds(0.1, math.nan)
    assert ss.finds(0.12, 0.1, margin=0.25) and not ss.finds(0.12, 0.1, margin=0.1)


def test_find_rate_and_effort_come_from_stats():
    from evorobo.stats.effort import minimum_effort
    from evorobo.stats.rates import clopper_pearson

    rows = [{"run": i, "best": 0.1, "found": i < 3, "first": [10, 50, 120, -1, -1][i]}
            for i in range(5)]
    s = ss.summarise(rows, population=300, generations=300)
    assert s["found"] == 3 and s["runs"] == 5 and s["rate"] == 0.6
    assert s["rate_ci"] == pytest.approx(list(clopper_pearson(3, 5)))
    e = minimum_effort([10, 50, 120, -1, -1], 300, 300)
    assert s["effort"] == e.effort and s["effort_generation"] == e.generation
    assert s["effort_ci"][0] <= s["effort"] <= s["effort_ci"][1]
    none = ss.summarise([{"run": 0, "best": 1.0, "found": False, "first": -1}], 300, 300)
    assert none["effort"] is None and none["rate"] == 0.0
    assert "unbounded" in ss.search_md({"baseline": {"A": {**none, "optimum": 0.1}}})




def _land(a_opt=0.15, b_opt=0.11, a_robot=0.31, b_robot=0.12):
    def case(opt, robot):
        e = {"fitness": opt, "ci": [opt - 0.01, opt + 0.01], "type": "other"}
        r = {**e, "fitness": robot, "ci": [robot - 0.01, robot + 0.01]}
        return {"optimum": e, "class_optima": {"other": e},
                "chapter_robot": {"tree": "t", "table": {}, "free": r,
                                  "constrained": {**r, "type": "II"}},
                "model": {}, "classes": 335, "tables_total": 625, "budget": {},
                "tables": [{"rank": 0, **e}]}
    return {"A": case(a_opt, a_robot), "B": case(b_opt, b_robot)}


def test_motor_evidence_rule():
    chapter = symmetry.CHAPTER

    def stored(**cases):
        return {"readings": {"x": {"what": "x", "cases": cases}}}
    good = _land(a_opt=0.2, b_opt=0.26, a_robot=0.22, b_robot=0.28)
    rows = ss.motor_evidence(stored(**good), chapter)
    assert rows[0]["moves_default"] and rows[0]["robots_near"] and rows[0]["optima_near_table2"]
    far = _land(a_opt=0.03, b_opt=0.26, a_robot=0.034, b_robot=0.28)  # A's optimum far below
    assert not ss.motor_evidence(stored(**far), chapter)[0]["moves_default"]
    off = _land(a_opt=0.2, b_opt=0.26, a_robot=0.4, b_robot=0.28)  # Table 3's robot far off
    r = ss.motor_evidence(stored(**off), chapter)[0]
    assert not r["robots_near"] and not r["moves_default"]
    assert not r["cases"]["A"]["evidence"] and r["cases"]["B"]["evidence"]  # B's on its own
    assert "no" in ss.motor_md([r])


def test_the_landscape_is_stored_from_its_folders(tmp_path):
    from evorobo.errors import UserError
    from evorobo.tasks.pursuit.model import Arena

    arena = Arena("A")
    e = {"fitness": 0.2, "ci": [0.19, 0.21], "type": "I", "table": {}, "morph": [0] * 6,
         "bias_deg": -100.0, "theta_cpa": None, "rank": 0, "sd": 0.1}
    res = {"case": "A", "model": {"case": "A", "turn": "pivot", "backward_speed": 1.0,
                                  "stop": "coast"}, "classes": 335, "tables_total": 625,
           "budget": {"validate_trials": 200}, "optimum": e, "class_optima": {"I": e},
           "tables": [e], "chapter_robot": {"tree": "t", "table": {}, "free": e,
                                            "constrained": {**e, "constraint": "c"}}}
    d = tmp_path / "pivot"
    d.mkdir()
    (d / "landscape_A.json").write_text(json.dumps(res))
    out = ss.store([str(d)])
    c = out["readings"]["pivot"]["cases"]["A"]
    assert c["optimum"]["fitness"] == 0.2 and c["tables"] == []  # only the default's are kept
    d0 = tmp_path / "default"
    d0.mkdir()
    (d0 / "landscape_A.json").write_text(json.dumps(
        {**res, "model": {**res["model"], "turn": "spin"}}))
    assert ss.store([str(d0)])["readings"]["default"]["cases"]["A"]["tables"] == [
        {"rank": 0, "fitness": 0.2, "ci": [0.19, 0.21], "type": "I"}]
    assert "pivot" in ss.landscape_md(out)
    wrong = tmp_path / "back50"  # run under pivot turns, named after another reading
    wrong.mkdir()
    (wrong / "landscape_A.json").write_text(json.dumps(res))
    with pytest.raises(UserError, match="was run under"):
        ss.store([str(wrong)])
    with pytest.raises(UserError, match="named after a reading"):
        ss.store([str(tmp_path)])
    assert arena.motor_reading() == ss.READINGS["default"][0]


def _names(params):
    return {(s["case"], s["noise"]): s["name"] for s in symmetry.make_specs(params, "symmetry")}


def test_search_variants_names_and_configs():
    base = _names(symmetry.FULL)
    want = {"mut-node": ("-mut-node", {"mutation_unit": "node"}, 0.0),
            "mut60": ("-mut60", {}, 0.6),
            "morph-uniform": ("-morph-uniform", {"morph_mutation": "uniform"}, 0.1),
            "mutdepth1": ("-mutdepth1", {"mutation_depth": 1}, 0.1)}
    for name, (suffix, genome, mutation) in want.items():
        assert name in sv.VARIANTS and name in sv.SEARCH_VARIANTS
        p = sv.variant_params(symmetry.FULL, name)
        got = _names(p)
        assert got[("A", 0)] == base[("A", 0)] + suffix
        spec = next(s for s in symmetry.make_specs(p, "symmetry") if s["noise"] == 0)
        cfg = resolve_config(spec["config"])
        assert cfg["evolution"]["mutation"] == mutation
        for k, v in genome.items():
            assert cfg["genome"][k] == v
        assert config_hash(cfg) != config_hash(resolve_config(
            next(s for s in symmetry.make_specs(symmetry.FULL, "symmetry")
                 if s["noise"] == 0)["config"]))
    # the baseline's configs carry none of the new keys: same dicts, hashes and names
    for spec in symmetry.make_specs(symmetry.FULL, "symmetry"):
        cfg = resolve_config(spec["config"])
        assert not {"mutation_unit", "node_rate", "morph_mutation"} & set(cfg["genome"])
        assert not {"turn", "backward_speed", "stop"} & set(cfg["task"])
        assert spec["config"]["genome"] == {"kind": "pursuit"}
    assert sv.variant_params(symmetry.QUICK, "mut-node").population == symmetry.QUICK.population


def test_motor_task_keys_are_omitted_at_their_defaults():
    spec = next(s for s in symmetry.make_specs(symmetry.FULL, "symmetry") if s["noise"] == 0)
    cfg = resolve_config(spec["config"])
    read = {**spec["config"], "task": {**spec["config"]["task"], "turn": "pivot",
                                        "backward_speed": 0.5, "stop": "brake"}}
    rc = resolve_config(read)
    assert (rc["task"]["turn"], rc["task"]["backward_speed"], rc["task"]["stop"]) == \
        ("pivot", 0.5, "brake")
    explicit = {**spec["config"], "task": {**spec["config"]["task"], "turn": "spin",
                                            "backward_speed": 1.0, "stop": "coast"}}
    assert config_hash(resolve_config(explicit)) == config_hash(cfg)
    arena = symmetry.stored_task(rc).arena()
    assert (arena.turn, arena.backward_speed, arena.stop) == ("pivot", 0.5, "brake")
    assert np.array_equal(symmetry.stored_task(cfg).arena().torques()[3], [-1.0, -1.0])
