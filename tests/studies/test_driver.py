"""The study driver on a stand-in study (nothing evolved): the options in their order, the
preset and its checks, the overrides, the files written together, the console's last line,
a damaged database, and the report page's frame."""

import argparse
import json
import sqlite3
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import pytest

from evorobo.errors import UserError
from evorobo.studies import driver


@dataclass(frozen=True)
class Params:
    runs: int = 5
    seed: int = 11
    size: int = 3


def _plan(params, prefix):
    return [{"name": f"{prefix}-a", "label": "a", "config": {
        "experiment": {"name": f"{prefix}-a", "seed": params.seed, "runs": params.runs},
        "task": {"kind": "ant"}, "evolution": {"population": params.size}}}]


def _analyse(db, specs, params, out):
    return {"names": [s["name"] for s in specs], "runs": params.runs,
            "seeds": [s["config"]["experiment"]["seed"] for s in specs]}


def _files(result):
    return {"stub.json": json.dumps(result), "stub.md": f"# {result['names']}\n"}


def _lines(result, out, con):
    con.print(f"{len(result['names'])} experiment(s)", markup=False)


STUB = driver.Recipe(name="stub", title="stub study", presets=driver.Presets(
    full=Params(), quick=Params(runs=2, size=1)), plan=_plan, analyse=_analyse, files=_files,
    lines=_lines)


def _parse(argv, study=STUB):
    p = argparse.ArgumentParser()
    driver.add_options(p, study, quick="quick help", runs="runs help")
    return p, p.parse_args(argv)


def test_the_shared_options_in_their_order():
    p, args = _parse([])
    flags = [a.option_strings[0] for a in p._actions if a.option_strings][1:]
    assert flags == ["--quick", "--db", "--workers", "--runs", "--out", "--analyse-only",
                     "--quiet", "--set", "--seed"]
    assert "the preset's, 11" in p.format_help()
    assert (args.quick, args.runs, args.seed, args.set, args.workers) == (False, None, None,
                                                                          [], 1)


def test_preset_runs_and_own_options():
    assert driver.preset(STUB, _parse(["--quick"])[1]) == Params(runs=2, size=1)
    assert driver.preset(STUB, _parse(["--runs", "7"])[1]) == Params(runs=7)
    with pytest.raises(UserError, match=r"^--runs: must be at least 2, got 1$"):
        driver.preset(STUB, _parse(["--runs", "1"])[1])
    seen = []
    own = driver.Recipe(**{**STUB.__dict__, "configure": lambda p, a: seen.append(a) or p,
                          "with_runs": lambda p, n: Params(runs=n * 10)})
    assert driver.preset(own, _parse(["--runs", "3"], own)[1]) == Params(runs=30) and seen


def test_overrides_and_seed_rename_every_experiment():
    _, args = _parse(["--set", "evolution.population=9", "--seed", "4"])
    (spec,) = driver.overridden(_plan(Params(), "stub"), args)
    assert spec["name"] == "stub-a-evolution.population=9-experiment.seed=4"
    assert spec["config"]["evolution"]["population"] == 9
    assert spec["config"]["experiment"]["seed"] == 4
    assert driver.overridden(_plan(Params(), "stub"), _parse([])[1]) == _plan(Params(), "stub")


def test_drive_analyse_only_writes_the_files_and_says_where(tmp_path, capsys):
    db = tmp_path / "s.db"
    _, args = _parse(["--quick", "--analyse-only", "--db", str(db), "--seed", "3"])
    assert driver.drive(STUB, args) == 0
    out = tmp_path / "stub-quick"
    result = json.loads((out / "stub.json").read_text())
    assert result == {"names": ["stub-quick-a-experiment.seed=3"], "runs": 2, "seeds": [3],
                      "seconds_running": None, "workers": 1}
    assert (out / "stub.md").read_text().startswith("# ")
    lines = capsys.readouterr().out.splitlines()
    assert lines == ["1 experiment(s)", f"tables, figures and stub.json in {out}"]


def test_drive_runs_the_plan_then_analyses(tmp_path, monkeypatch, capsys):
    ran = []
    monkeypatch.setattr(driver, "run_plan", lambda specs, db, workers, **kw: ran.append(
        ([s["name"] for s in specs], workers, kw["title"])))
    _, args = _parse(["--db", str(tmp_path / "s.db"), "--out", str(tmp_path / "o"),
                      "--runs", "3"])
    assert driver.drive(STUB, args) == 0
    assert ran == [(["stub-a"], 1, "stub study")]
    result = json.loads((tmp_path / "o" / "stub.json").read_text())
    assert result["runs"] == 3 and result["seconds_running"] >= 0
    assert capsys.readouterr().out.endswith(" s of runs\n")


def test_bad_workers_and_seed_refused_before_any_work(tmp_path):
    for argv, msg in ((["--workers", "0"], "--workers"), (["--seed", "-2"], "--seed")):
        _, args = _parse(["--db", str(tmp_path / "s.db"), *argv])
        with pytest.raises(UserError, match=f"^{msg}: "):
            driver.drive(STUB, args)
    assert not any(tmp_path.iterdir())


def test_files_are_written_together_or_not_at_all(tmp_path):
    out = tmp_path / "out"
    (out / "b.md").mkdir(parents=True)  # the second file cannot be written
    with pytest.raises(UserError, match="b.md"):
        driver.write_files(out, {"a.json": "{}", "b.md": "x"})
    assert not (out / "a.json").exists()
    db = tmp_path / "x.db"
    db.write_text("")
    with pytest.raises(UserError):  # the database is an input, never an output
        driver.write_files(tmp_path, {"x.db": "oops"}, db)
    assert db.read_text() == ""


def test_a_damaged_database_is_one_line():
    def broken():
        raise sqlite3.DatabaseError("file is not a database")

    with pytest.raises(UserError, match=r"^d\.db: damaged or unreadable database \(file is"):
        driver.analysed(broken, Path("d.db"))


def test_report_page_per_preset_and_failed_analysis(tmp_path, monkeypatch):
    import evorobo.report.blocks as blocks

    monkeypatch.setattr(blocks, "generic_table", lambda names, data, title: {"title": title})

    def result(db, out, quick):
        if not quick:
            raise UserError("full preset missing")
        return {"n": 1, "figures": []}

    def content(res, label):
        return {"tables": [{"title": f"t {label}"}], "findings": [f"n = {res['n']}"]}

    names = ["stub-quick-a", "stub-a", "other-x"]
    data = {"experiments": pd.DataFrame({"name": names})}
    sec = driver.report_page(STUB, content, tmp_path / "s.db", names, data, tmp_path,
                             result=result, replays=lambda n, d: ["replay"])
    assert sec["tables"] == [{"title": "t quick preset"},
                             {"title": "Per experiment (full preset)"}]
    assert sec["findings"] == ["n = 1"] and sec["replays"] == ["replay"]
    assert sec["errors"] == ["full preset: full preset missing"]
    only_full = driver.report_page(STUB, content, tmp_path / "s.db", ["stub-a"], data,
                                   tmp_path, result=result)
    assert only_full["findings"] == [] and len(only_full["errors"]) == 1


def test_study_page_one_table_figures_fallback_and_more(tmp_path):
    figdir = tmp_path / "fig"
    figdir.mkdir()

    def analysis(n):
        def run(folder, errors):
            if n == "bad":
                errors.append("bad: a part failed first")
                raise ValueError("no runs")
            (folder / f"{n}.png").write_bytes(b"png " + n.encode())
            errors.append(f"{n}: no pictures of the rest")
            return {"n": n}
        return run

    found = [driver.Found(n, [n], analysis(n), lambda k: f"p{k}") for n in ("a", "bad", "c")]
    seen = []

    def figures(res, label, folder):
        seen.append(folder.is_dir())
        return [folder / f"{label}.png"], {f"{label}.png": f"caption {label}"}

    sec = driver.study_page(
        found, lambda res, label: {"rows": [[label]], "findings": [f"found {res['n']}"]},
        ["a", "bad", "c"], {}, figdir, figures=figures,
        fallback=lambda f, exc, data: {"errors": [f"{f.label} failed: {exc}"],
                                       "rows": [[f.label, "–"]]},
        table=lambda rows: {"title": "all", "rows": rows},
        replays=lambda names, data: [f"replay of {len(names)}"],
        more=lambda names, data, fd: {"tables": [{"title": "stored"}], "replays": ["stored"]})
    assert sec["tables"] == [{"title": "all", "rows": [["a"], ["bad", "–"], ["c"]]},
                             {"title": "stored"}]
    assert sec["errors"] == ["a: no pictures of the rest", "bad: a part failed first",
                             "bad failed: no runs", "c: no pictures of the rest"]
    assert sec["findings"] == ["found a", "found c"] and seen == [True, True]
    # a callable prefix gets the number of figures so far; the files are copied
    assert sec["figures"] == [{"file": "p0-a.png", "caption": "caption a"},
                              {"file": "p1-c.png", "caption": "caption c"}]
    assert (figdir / "p1-c.png").read_bytes() == b"png c"
    assert sec["replays"] == ["replay of 3", "stored"]
    # the default fallback: the error and the generic table; no table without rows
    runs = pd.DataFrame({"experiment": ["bad"], "status": ["done"],
                         "first_success_generation": [None], "best_fitness": [3.0]})
    plain = driver.study_page([found[1]], lambda res, label: {}, ["bad"], {"runs": runs},
                              figdir, table=lambda rows: None)
    assert plain["errors"] == ["bad: a part failed first", "bad: no runs"]
    assert [t["title"] for t in plain["tables"]] == ["Per experiment (bad)"]
    assert plain["tables"][0]["rows"][0][:2] == ["bad", "1"]
