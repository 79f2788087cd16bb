"""`evorobo study baseline --power`: its experiments are the validation's at 600 steps, the
DEAP runs resume from their JSON lines (a line cut short is run again), the quick preset end
to end, and bad input (one line, exit 2, nothing written)."""

import json

import pytest

from evorobo.cli import main
from evorobo.errors import UserError
from evorobo.tasks.resolve import resolve_config
from evorobo_studies.baseline.plan import koza_config
from evorobo_studies.baseline.power import analysis as power


def test_the_evorobo_experiments_are_kozas_settings_with_either_initialisation_and_crossover():
    plain, crossed, cx, both = power.plan(power.POWER)
    assert plain["name"] == "mempow-santafe-koza-600"
    assert crossed["name"] == "mempow-santafe-koza-600-deapinit"
    assert cx["name"] == "mempow-santafe-koza-600-deapcx"
    assert both["name"] == "mempow-santafe-koza-600-deapboth"
    ref = resolve_config(koza_config("x", 600, 200))
    a, b, c_, d_ = (resolve_config(s["config"]) for s in (plain, crossed, cx, both))
    for c in (a, b, c_, d_):
        assert c["evolution"] == ref["evolution"] and c["task"] == ref["task"]
        assert c["experiment"]["seed"] == 1992 and c["experiment"]["runs"] == 200
    assert a["genome"] == ref["genome"]  # the validation's runs, first 200 of them
    assert "crossover_points" not in a["genome"]  # the default is not written: names, hashes
    assert b["genome"] == {**ref["genome"], "init_depths": "random"}
    assert c_["genome"] == {**ref["genome"], "crossover_points": "deap"}
    assert d_["genome"] == {**ref["genome"], "init_depths": "random", "crossover_points": "deap"}
    d = power.deap_specs(power.POWER, "mempow")
    assert [(s["name"], s["init"], s["runs"]) for s in d] == [
        ("mempow-deap-koza-600", "deap", 200), ("mempow-deap-koza-600-ramped", "ramped", 200)]
    assert power.deap_specs(power.POWER, "mempow", 7)[0]["name"] == "mempow-deap-koza-600-seed=7"


def test_stored_lines_a_cut_line_and_a_damaged_file(tmp_path):
    path = tmp_path / "x-deap-power.jsonl"
    spec = power.deap_specs(power.POWER_QUICK, "mempow-quick")[0]
    good = {"experiment": spec["name"], **power._setup(spec, power.POWER_QUICK), "index": 0,
            "first_success": -1, "best": 30, "cpu_seconds": 0.1}
    path.write_text(json.dumps(good) + "\n" + '{"experiment": "mem')
    recs = power.read_deap(path)
    assert recs == [good]
    assert list(power._stored(recs, spec, power.POWER_QUICK, path)) == [0]
    power._mend(path)
    assert path.read_text() == json.dumps(good) + "\n"
    path.write_text('{"cut\n' + json.dumps(good) + "\n")
    with pytest.raises(UserError, match="damaged file"):
        power.read_deap(path)
    other = {**good, "steps": 400}
    with pytest.raises(UserError, match="was made with"):
        power._stored([other], spec, power.POWER_QUICK, path)


def test_quick_end_to_end_and_resume(tmp_path, capsys):
    pytest.importorskip("deap")
    db = tmp_path / "p.db"
    args = ["study", "baseline", "--power", "--quick", "--quiet", "--db", str(db)]
    assert main(args) == 0
    out = tmp_path / "memory-power-quick"
    res = json.loads((out / "power.json").read_text())
    assert list(res["rows"]) == ["evorobo", "evorobo-deapinit", "evorobo-deapcx",
                                 "evorobo-deapboth", "deap", "deap-ramped"]
    assert [r["runs"] for r in res["rows"].values()] == [4, 4, 4, 4, 2, 2]
    assert set(res["cross"]) == {"evorobo-deapinit vs deap", "deap-ramped vs evorobo",
                                 "evorobo vs evorobo-deapinit", "deap vs deap-ramped",
                                 "evorobo-deapcx vs deap", "evorobo-deapcx vs deap-ramped",
                                 "evorobo-deapboth vs deap", "evorobo-deapcx vs evorobo",
                                 "evorobo-deapboth vs evorobo-deapinit"}
    assert res["cross"]["evorobo-deapcx vs deap"]["against_deap"]
    assert not res["cross"]["evorobo-deapcx vs evorobo"]["against_deap"]
    # the runs with DEAP's crossover are other runs than evorobo's own (the same seed)
    assert (res["rows"]["evorobo-deapcx"]["best"] != res["rows"]["evorobo"]["best"]
            or res["rows"]["evorobo-deapcx"]["first_success"]
            != res["rows"]["evorobo"]["first_success"])
    tost = res["tests"]["success"]["tost"]
    assert tost["margin"] == 0.05 and "equivalent" in tost
    assert (out / "power_curves.png").stat().st_size > 5000
    md = (out / "power.md").read_text()
    assert "DEAP with evorobo's initialisation" in md
    assert "evorobo with DEAP's crossover and initialisation" in md
    line = next(x for x in md.splitlines() if x.startswith("- evorobo-deapcx vs deap: "))
    assert "TOST" in line  # (undefined here: no success in the quick runs)
    line = next(x for x in md.splitlines() if x.startswith("- evorobo-deapcx vs evorobo: "))
    assert "TOST" not in line
    assert "DEAP's crossover points in evorobo: against evorobo's own rule" in md
    lines = (tmp_path / "p-deap-power.jsonl").read_text().splitlines()
    assert len(lines) == 4
    # a second call runs nothing more, and the analysis alone gives the same numbers
    assert main(args) == 0
    assert (tmp_path / "p-deap-power.jsonl").read_text().splitlines() == lines
    assert main([*args, "--analyse-only"]) == 0
    again = json.loads((out / "power.json").read_text())
    assert again["rows"] == res["rows"] and again["tests"] == res["tests"]
    # a run whose line was cut short is run again, to the same result
    (tmp_path / "p-deap-power.jsonl").write_text("\n".join(lines[:3]) + "\n" + lines[3][:20])
    assert main(args) == 0
    redone = (tmp_path / "p-deap-power.jsonl").read_text().splitlines()
    assert len(redone) == 4

    def strip(line):
        r = json.loads(line)
        r.pop("cpu_seconds")
        return r

    assert strip(redone[3]) == strip(lines[3])
    capsys.readouterr()


@pytest.mark.parametrize("args,msg", [
    (["--power", "--margin", "0"], "--margin: must be in (0, 1)"),
    (["--power", "--margin", "1.5"], "--margin"),
    (["--power", "--deap-runs", "-1"], "--deap-runs: must be >= 0"),
    (["--power", "--cross-runs", "-2"], "--cross-runs: must be >= 0"),
    (["--power", "--runs", "1"], "--runs: must be at least 2"),
    (["--power", "--set", "evolution.population=10"], "--set"),
    (["--power", "--workers", "0"], "--workers"),
    (["--margin", "0.1"], "--margin: only with --power"),
    (["--cross-runs", "3"], "--cross-runs: only with --power"),
])
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, args, msg):
    db = tmp_path / "p.db"
    assert main(["study", "baseline", "--quick", "--quiet", "--db", str(db), *args]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
