"""`evorobo study jefferson` through the engine: a small run end to end (store, outputs, report
page), the perfect ant's analysis, resume after SIGKILL and worker invariance (each equal to an
uninterrupted run), and bad input (one line, exit 2, nothing written)."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from evorobo.cli import main
from evorobo.runs.store import Store
from tests.waiting import wait_for

ROOT = Path(__file__).resolve().parents[2]
SMALL = ["--population", "300", "--generations", "6", "--states", "8", "--quiet"]


def _gens(db):
    with Store(db, readonly=True) as s:
        g = s.generations()
        runs = s.runs()
    cols = ["experiment", "run", "generation", "best", "mean", "median", "worst", "evaluations"]
    return g[cols].values.tolist(), runs[["experiment", "index", "best_genome"]].values.tolist()


def test_small_run_writes_the_store_outputs_and_a_report_page(tmp_path, capsys):
    db, out = tmp_path / "e.db", tmp_path / "j"
    assert main(["study", "jefferson", "--quick", *SMALL, "--db", str(db), "--out",
                 str(out)]) == 0
    res = json.loads((out / "jefferson.json").read_text())
    assert res["experiment"].startswith("jefferson-quick-") and "genome.states=8" in \
        res["experiment"]
    assert res["population"] == 300 and res["states"] == 8 and res["bits"] == 3 + 8 * 2 * 5
    (run,) = res["runs"]
    gens = run["generations"]
    assert len(gens) == run["generations_run"] == 6
    assert [g["max"] for g in gens] == sorted(g["max"] for g in gens)  # one elite
    assert all(0 <= g["mean"] <= g["max"] <= 89 for g in gens)
    assert (out / "jefferson_fitness.png").stat().st_size > 1000
    assert "Run 0" in (out / "jefferson.md").read_text()
    assert "jefferson.json" in capsys.readouterr().out
    # --analyse reads the same experiment back without running anything; without --out the
    # files go next to the database, as every study's do
    assert main(["study", "jefferson", "--quick", *SMALL, "--db", str(db), "--analyse"]) == 0
    again = tmp_path / "jefferson-quick" / "jefferson.json"
    assert json.loads(again.read_text())["runs"] == res["runs"]
    from evorobo.studies.report_site import build_report

    rep = build_report(db, tmp_path / "report", quiet=True)
    assert "study-jefferson.html" in rep["pages"]
    html = (tmp_path / "report" / "study-jefferson.html").read_text()
    assert "Runs to the first perfect ant" in html and "jefferson-quick-" in html
    assert "FSM, 8 states" in html  # the best ant's replay


def test_a_perfect_ant_is_found_and_minimised(tmp_path):
    # Santa Fe at a generous step limit is easy enough for a small run to find a perfect ant
    from evorobo.tasks.ant.bits import ACTIONS, pack
    from evorobo.tasks.ant.kernel import run_tables
    from evorobo.tasks.ant.trails import load_trail

    out = tmp_path / "j"
    assert main(["study", "jefferson", "--population", "4096", "--states", "8",
                 "--generations", "60", "--trail", "santafe", "--steps", "3000", "--seed", "3",
                 "--db", str(tmp_path / "e.db"), "--out", str(out), "--quiet"]) == 0
    (run,) = json.loads((out / "jefferson.json").read_text())["runs"]
    fp = run["first_perfect"]
    assert fp is not None and run["generations_run"] == fp["generation"] + 1
    assert fp["food"] == 89
    assert 1 <= fp["minimal_states"] <= fp["reachable_states"] <= 8
    assert fp["trail_states"] <= fp["visited_states"] <= fp["reachable_states"]
    trail = load_trail("santafe")
    for m in (fp["trail_machine"], {**fp["minimal"], "start": 0}):
        a = np.array([[ACTIONS.index(x) for x in row] for row in m["action"]])
        food, _ = run_tables(pack(a[None], np.array(m["next"])[None]), trail, 3000,
                             np.array([m["start"]]))
        assert food[0] == 89


def test_one_and_two_workers_give_the_same_runs(tmp_path):
    for name, flags in (("w1", ["--workers", "1"]), ("w2", ["--workers", "2"]),
                        ("e2", ["--eval-workers", "2"])):
        assert main(["study", "jefferson", *SMALL, "--runs", "2", *flags,
                     "--db", str(tmp_path / f"{name}.db"), "--out", str(tmp_path / name)]) == 0
    assert _gens(tmp_path / "w1.db") == _gens(tmp_path / "w2.db") == _gens(tmp_path / "e2.db")


def test_sigkill_then_resume_equals_an_uninterrupted_run(tmp_path):
    # long enough (about 0.5 s a segment of 10 generations on a quiet machine, 5 segments) to
    # be killed between its first segment and its last (the kill follows the first segment's
    # commit within a poll of 0.01 s; the assert below fails if the run got to its end)
    args = ["--population", "10000", "--generations", "50", "--no-stop", "--quiet"]
    assert main(["study", "jefferson", *args, "--db", str(tmp_path / "ref.db"), "--out",
                 str(tmp_path / "ref")]) == 0
    db = tmp_path / "k.db"
    cmd = [sys.executable, "-m", "evorobo", "study", "jefferson", *args, "--db", str(db),
           "--out", str(tmp_path / "k")]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    def a_segment() -> bool:
        try:
            with Store(db, readonly=True) as s:
                return s.con.execute("SELECT COUNT(*) FROM segments").fetchone()[0] >= 1
        except Exception:
            return False

    try:
        wait_for(a_segment, "the study stored its first segment", proc=proc, every=0.01)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
    with Store(db, readonly=True) as s:  # killed between its first and last segment
        assert s.runs()["status"].tolist() != ["done"]
    assert main(["study", "jefferson", *args, "--db", str(db), "--out",
                 str(tmp_path / "k")]) == 0
    assert _gens(db) == _gens(tmp_path / "ref.db")


def test_truncation_selection_is_an_option_with_its_ratio(tmp_path):
    """`--selection truncation` breeds from the best half unless `--truncation-ratio` says
    otherwise; the experiment is named after both, and the default experiment's name and
    config are as before (no ratio in its name)."""
    import argparse

    from evorobo_studies.jefferson.plan import config
    from evorobo_studies.jefferson.study import STUDY

    p = argparse.ArgumentParser()
    STUDY.add_arguments(p)
    plain = config(p.parse_args([]))
    assert plain["experiment"]["name"] == "jefferson"
    assert plain["evolution"]["selection"] == "tournament"
    t = config(p.parse_args(["--selection", "truncation"]))
    assert t["evolution"]["selection"] == "truncation"
    assert t["evolution"]["selection_ratio"] == 0.5
    assert t["experiment"]["name"] == ("jefferson-evolution.selection=truncation-"
                                       "evolution.selection_ratio=0.5")
    t2 = config(p.parse_args(["--selection", "truncation", "--truncation-ratio", "0.1"]))
    assert t2["evolution"]["selection_ratio"] == 0.1
    out = tmp_path / "j"
    assert main(["study", "jefferson", *SMALL, "--selection", "truncation",
                 "--truncation-ratio", "0.2", "--db", str(tmp_path / "t.db"), "--out",
                 str(out)]) == 0
    res = json.loads((out / "jefferson.json").read_text())
    assert "selection_ratio=0.2" in res["experiment"]
    gens = res["runs"][0]["generations"]
    assert [g["max"] for g in gens] == sorted(g["max"] for g in gens)  # the elite stays


def test_summary_share_and_first_generation_on_hand_made_runs():
    from evorobo_studies.jefferson.analysis import summary, summary_line

    runs = [{"first_perfect": {"generation": g}, "generations_run": g + 1}
            for g in (390, 251, 222)]
    runs += [{"first_perfect": None, "generations_run": 1000},
             {"first_perfect": None, "generations_run": 40}]  # still running: left out
    s = summary(runs, 1000)
    assert (s["runs"], s["perfect"], s["share"]) == (4, 3, 0.75)
    # Clopper-Pearson of 3/4: [Beta(0.025; 3, 2), Beta(0.975; 4, 1)] = [0.1941, 0.9937]
    assert s["share_ci"] == pytest.approx([0.19412, 0.99369], abs=1e-5)
    assert s["first_generations"] == [222, 251, 390] and s["median"] == 251
    assert s["median_ci"] == [222, 390] and s["median_ci_coverage"] == 0.75
    assert s["mean"] == pytest.approx(863 / 3)
    line = summary_line(s)
    assert "3 of 4 runs" in line and "median generation 251 [222, 390]" in line


def test_markdown_says_a_stopped_run_is_not_finished():
    """A run stopped before its limit (or not started) is not printed as a run that found no
    perfect ant: the summary leaves it out, and so does the line."""
    from evorobo_studies.jefferson.analysis import markdown, summary

    def run(index, gens, best):
        return {"index": index, "first_perfect": None, "generations_run": gens, "best": best,
                "generation_seconds_median": None}

    runs = [run(0, 1000, 86.0), run(1, 110, float("nan")), run(2, 0, float("nan"))]
    res = {"experiment": "j", "population": 100, "states": 32, "bits": 453, "trail": "johnmuir",
           "steps": 200, "seed": 1991, "food": 89, "runs": runs, "summary": summary(runs, 1000),
           "config": {"evolution": {"selection": "truncation", "elitism": 1, "crossover": 1.0,
                                    "generations": 1000},
                      "genome": {"bit_rate": None}}}
    text = markdown(res)
    assert "Run 0: no perfect ant in 1000 generations (best 86 of 89)." in text
    assert "Run 1: not finished (110 of 1,000 generations stored" in text
    assert "Run 2: not finished (0 of 1,000 generations stored" in text
    assert "nan" not in text
    assert "0 of 1 runs found a perfect ant" in text


@pytest.mark.parametrize("args,msg", [
    (["--trail", "nowhere"], "not a built-in trail"),
    (["--steps", "0"], "--steps"),
    (["--population", "1"], "--population"),
    (["--population", "4000000000"], "--population"),
    (["--states", "0"], "--states"),
    (["--generations", "0"], "--generations"),
    (["--mutation", "2"], "--mutation"),
    (["--crossover", "1.5"], "--crossover"),
    (["--elitism", "2000"], "--elitism"),
    (["--set", "genome.length=5"], "genome.length"),
    (["--workers", "0"], "--workers"),
    (["--truncation-ratio", "0.3"], "--truncation-ratio: only with --selection truncation"),
    (["--selection", "truncation", "--truncation-ratio", "0"], "--truncation-ratio"),
    (["--selection", "truncation", "--truncation-ratio", "1.5"], "--truncation-ratio"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, msg):
    db = tmp_path / "e.db"
    assert main(["study", "jefferson", "--quick", "--quiet", "--db", str(db), "--out",
                 str(tmp_path / "x"), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and "\n" not in err and "Traceback" not in err
    assert not (tmp_path / "x").exists() and not db.exists()
