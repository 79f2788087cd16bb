"""The report for a database of one's own experiments: what the index leads with, experiment
pages named by slugs, the fitness curve as median and quartiles, the direction label, the
comparison page, CSV beside every table, no empty figure."""

from __future__ import annotations

import csv
import io
import json
import re

import numpy as np
import pandas as pd
import pytest

from evorobo.cli import main
from evorobo.report import curves, html, svg
from evorobo.report.blocks import task_maximizes


def _ant(name: str, states: int, seed: int, runs: int = 3, **evo) -> dict:
    return {"experiment": {"name": name, "seed": seed, "runs": runs},
            "task": {"kind": "ant", "trail": "santafe", "steps": 300},
            "genome": {"kind": "fsm", "states": states},
            "evolution": {"population": 16, "generations": 4, "selection": "tournament",
                          "tournament_size": 2, "crossover": 0.6, "mutation": 0.3,
                          "elitism": 1, "top_k": 2, **evo}}


OWN = [_ant("my-ant-a", 3, 1), _ant("My Ant B", 5, 2), _ant("my ant b", 5, 3),
       _ant("###", 2, 4, runs=1), _ant("ant-minimised", 3, 5, maximize=False),
       _ant("=HYPERLINK(evil)", 2, 6, runs=1)]
PENDING = _ant("never-ran", 3, 7)


@pytest.fixture(scope="module")
def own_site(tmp_path_factory):
    from evorobo.runs.batch import run_experiment
    from evorobo.runs.store import Store
    from evorobo.tasks.resolve import resolve_config

    tmp = tmp_path_factory.mktemp("own")
    db = tmp / "own.db"
    for raw in OWN:
        run_experiment(resolve_config(raw), db, workers=1, quiet=True)
    with Store(db) as s:  # registered, nothing run: no generation stored
        s.ensure_experiment(resolve_config(PENDING))
    out = tmp / "site"
    assert main(["report", "--db", str(db), "--out", str(out)]) == 0
    return out


def _tables(text: str) -> list[str]:
    return re.findall(r"<table.*?</table>(?:<div class=\"download\">.*?</div>)?", text, re.S)


# -- index, slugs --------------------------------------------------------------------------------


def test_index_leads_with_own_experiments(own_site):
    index = (own_site / "index.html").read_text()
    assert "No results yet" not in index
    assert "of your own" in index and "<h2>Your experiments</h2>" in index
    # no study section: the built-in studies are one line, after the experiments
    assert 'class="study"' not in index
    assert index.index("Your experiments") < index.index("Built-in studies not in this database")
    for raw in OWN + [PENDING]:
        assert html.esc(raw["experiment"]["name"]) in index
    # no page for a built-in study with no experiment here (the index names its command)
    pages = json.loads((own_site / "pages.json").read_text())["pages"]
    assert not list(own_site.glob("study-*.html"))
    assert not [p for p in pages if p.startswith("study-")]
    assert 'href="study-' not in index and "<code>evorobo study memory" in index


def test_pages_are_named_by_unique_safe_slugs(own_site):
    pages = json.loads((own_site / "pages.json").read_text())["pages"]
    exp_pages = sorted(p for p in pages if p.startswith("exp-"))
    assert exp_pages == sorted(["exp-my-ant-a.html", "exp-my-ant-b.html", "exp-my-ant-b-2.html",
                                "exp-experiment.html", "exp-ant-minimised.html",
                                "exp-hyperlink-evil.html", "exp-never-ran.html"])
    assert "Experiment My Ant B" in (own_site / "exp-my-ant-b.html").read_text()
    assert "Experiment my ant b" in (own_site / "exp-my-ant-b-2.html").read_text()


def test_slug_helpers():
    s = html.unique_slugs(["a b", "A-B", "a_b", "", "Ünïcödé ✓", "x" * 200, "a-b-2"])
    assert list(s.values()) == ["a-b", "a-b-2", "a-b-3", "experiment", "unicode",
                                "x" * 60, "a-b-2-2"]
    assert all(re.fullmatch(r"[a-z0-9-]+", v) for v in s.values())


# -- experiment pages: curve, direction, no empty figure -----------------------------------------


def test_direction_label_comes_from_the_config_and_task(own_site):
    text = (own_site / "exp-ant-minimised.html").read_text()
    assert "lower is better" in text and "higher is better" not in text
    assert "evolution.maximize" in text
    svg_text = (own_site / "figures" / "chart-ant-minimised-fitness.svg").read_text()
    assert "fitness (lower is better)" in svg_text
    a = (own_site / "exp-my-ant-a.html").read_text()
    assert "higher is better" in a and "ant task's own direction" in a


def test_direction_unknown_is_not_guessed():
    cfg = {"task": {"kind": "no-such-task"}, "genome": {}, "evolution": {}}
    assert task_maximizes(cfg) is None
    assert task_maximizes({**cfg, "evolution": {"maximize": False}}) is False
    assert html.better_text(None) == "direction unknown"


def test_median_and_quartile_band_over_runs(own_site):
    svg_text = (own_site / "figures" / "chart-my-ant-a-fitness.svg").read_text()
    assert svg_text.count('class="band"') == 1
    assert svg_text.count("<polyline") == 3 + 2  # 3 single runs, the median, the mean
    rows = list(csv.DictReader(io.StringIO(
        (own_site / "figures" / "chart-my-ant-a-fitness-data.csv").read_text())))
    # the data behind the chart agrees with the runs table's final values
    runs = list(csv.DictReader(io.StringIO((own_site / "tables" / "my-ant-a-runs.csv")
                                           .read_text())))
    finals = sorted(float(r["best fitness"]) for r in runs)
    assert float(rows[-1]["median best"]) == pytest.approx(np.median(finals))
    assert float(rows[-1]["q25 best"]) <= float(rows[-1]["median best"]) <= float(
        rows[-1]["q75 best"])
    # one run: a line, no band
    one = (own_site / "figures" / "chart-experiment-fitness.svg").read_text()
    assert 'class="band"' not in one


def test_no_empty_figure_a_sentence_instead(own_site):
    text = (own_site / "exp-never-ran.html").read_text()
    assert "No generation has been stored yet" in text
    assert 'class="fig' not in text
    assert not (own_site / "figures" / "chart-never-ran-fitness.svg").exists()
    for f in (own_site / "figures").glob("*.svg"):
        t = f.read_text()
        assert "<polyline" in t and "no data" not in t, f.name


def test_summarise_median_quartiles_and_early_stop():
    gens = pd.DataFrame({"run": [0, 0, 0, 1, 1, 2, 2, 2], "generation": [0, 1, 2, 0, 1, 0, 1, 2],
                         "best": [1.0, 2.0, 3.0, 5.0, 9.0, 0.0, 4.0, 8.0]})
    runs = pd.DataFrame({"index": [0, 1, 2], "status": ["done", "done", "done"]})
    c = curves.summarise(gens, runs)
    assert c["generation"] == [0, 1, 2] and c["n"] == [3, 3, 3]
    assert c["median"] == [1.0, 4.0, 8.0]  # run 1 stopped at generation 1 and keeps its 9
    assert c["q25"][2] == pytest.approx(np.percentile([3, 9, 8], 25))
    runs.loc[1, "status"] = "running"  # a run in progress counts only where it has reached
    c = curves.summarise(gens, runs)
    assert c["n"] == [3, 3, 2] and c["median"][2] == 5.5
    assert curves.summarise(gens.iloc[:0], runs) is None


def test_charts_without_data_and_axis_ranges():
    assert svg.line_chart([{"label": "x", "x": [0, 1], "y": [None, float("nan")]}],
                          "t", "x", "y") is None
    assert svg.y_range([0.0, 0.0]) == (0.0, 1.0)  # a flat zero line: not on -0.04..0.04
    assert svg.y_range([5.0, 5.0]) == pytest.approx((4.5, 5.5))
    assert svg.y_range([0.0, 10.0])[0] == 0.0  # non-negative data never gets a negative axis
    lo, hi = svg.y_range([-2.0, -1.0])
    assert lo < -2.0 and hi == pytest.approx(-0.96)


# -- comparison, CSV ------------------------------------------------------------------------------


def test_comparison_overlays_experiments_of_a_task(own_site):
    text = (own_site / "compare.html").read_text()
    # ant maximised: 5 experiments with generations (never-ran has none), one chart
    charts = re.findall(r'src="(figures/chart-compare-[^"]+\.svg)"', text)
    assert len(charts) == 1
    svg_text = (own_site / charts[0]).read_text()
    assert ">generation</text>" in svg_text  # one strategy, one population: by generation
    for name in ("my-ant-a", "My Ant B", "my ant b", "###"):
        assert f">{html.esc(name)}</text>" in svg_text
    assert "ant-minimised" not in svg_text  # another direction: its own group
    assert "lower is better, 1 experiment" in text and "nothing to overlay" in text
    assert "genome.states" in text  # the settings in which they differ


def test_every_table_has_its_csv(own_site):
    n_tables = 0
    for page in json.loads((own_site / "pages.json").read_text())["pages"]:
        text = (own_site / page).read_text()
        for t in _tables(text):
            n_tables += 1
            m = re.search(r'<a class="csv" href="(tables/[a-z0-9-]+\.csv)" download>', t)
            assert m, f"{page}: a table without its CSV"
            rows = list(csv.reader(io.StringIO((own_site / m.group(1)).read_text())))
            shown = t.count("<tr>") - 1
            assert len(rows) - 1 >= shown, f"{page}: {m.group(1)} has fewer rows than shown"
    assert n_tables >= 10
    own = list(csv.DictReader(io.StringIO((own_site / "tables" / "index-own.csv").read_text())))
    names = {r["experiment"] for r in own}
    assert "'=HYPERLINK(evil)" in names  # a formula-like name stays text in a spreadsheet
    a = next(r for r in own if r["experiment"] == "my-ant-a")
    assert float(a["best run's fitness"]) > 0 and a["fitness direction"] == "higher is better"


def test_csv_cells():
    assert html.csv_cell("=1+1") == "'=1+1" and html.csv_cell("-3.5") == "-3.5"
    assert html.csv_cell(float("nan")) == "" and html.csv_cell(np.float64(2.5)) == 2.5
    assert html.csv_text(["a", "b"], [[1, "x,y"]]) == 'a,b\n1,"x,y"\n'


def test_comparison_charts_keep_same_settings_together():
    from evorobo.report.compare_page import PER_COMPARISON, ExperimentView, _chunks

    def e(name, trail):
        return ExperimentView(name=name, cfg={"task": {"kind": "ant", "trail": trail}}, runs=None,
                   gens=None, elites=None, slug=name)

    a = [e(f"a{k}", "santafe") for k in range(PER_COMPARISON)]
    b = [e(f"b{k}", "johnmuir") for k in range(3)]
    c = [e(f"c{k}", f"t{k}") for k in range(PER_COMPARISON + 2)]  # each its own settings
    assert [len(x) for x in _chunks(a + b)] == [PER_COMPARISON, 3]
    assert [len(x) for x in _chunks(b + c)] == [PER_COMPARISON, 5]
    assert all({y.cfg["task"]["trail"] for y in x} == {"santafe"} for x in _chunks(a)[:1])
    assert sum(map(len, _chunks(a + b + c))) == len(a + b + c)


def test_symmetry_figures_without_data_become_sentences():
    from evorobo_studies.symmetry.page import figures_with_data as _symmetry_figures_with_data

    figs = ["/x/fig9_theta_cpa.png", "/x/fig10_theta_vs_fitness.png", "/x/table8_noise.png",
            "/x/fitness_curves.png"]
    none = {"cases": {"A": {"theta": []}, "B": {"theta": []}},
            "noise": {"A": {0: {"incidence": 0.0}, 50: {"incidence": 0.0}}}, "figures": figs}
    keep, why = _symmetry_figures_with_data(none)
    assert keep == ["/x/fitness_curves.png"] and len(why) == 2
    some = {"cases": {"A": {"theta": [3.0]}, "B": {"theta": []}},
            "noise": {"A": {0: {"incidence": 0.25}, 50: {"incidence": 0.0}}}, "figures": figs}
    assert _symmetry_figures_with_data(some) == (figs, [])


# -- provenance ------------------------------------------------------------------------------------


def test_experiment_page_says_how_to_reproduce(own_site):
    from evorobo import __version__

    text = (own_site / "exp-my-ant-a.html").read_text()
    sec = text[text.index("<h2>Reproduce</h2>"):text.index("<h2>Config</h2>")]
    for label in ("evorobo version", "git commit", "Python", "numpy", "numba", "scipy",
                  "platform", "command line", "config hash"):
        assert f"<td>{label}</td>" in sec, label
    assert __version__ in sec and "Warning" not in sec
    rows = dict(list(csv.reader(io.StringIO((own_site / "tables" / "my-ant-a-reproduce.csv")
                                           .read_text())))[1:])
    assert len(rows["config hash"]) == 64 and rows["Python"].count(".") == 2


def test_reproduce_warns_when_resumed_with_other_software(tmp_path):
    from evorobo.runs.batch import run_experiment
    from evorobo.runs.store import Store
    from evorobo.tasks.resolve import resolve_config

    db = tmp_path / "r.db"
    raw = _ant("resumed", 2, 9, runs=1)
    run_experiment(resolve_config(raw), db, workers=1, quiet=True)
    with Store(db) as s:  # as if a later command of another version resumed it
        s.con.execute("UPDATE provenance SET data = json_set(data, '$.evorobo', '0.0.1') "
                      "WHERE event = 'created'")
        s.con.commit()
    raw["experiment"]["runs"] = 2
    run_experiment(resolve_config(raw), db, workers=1, quiet=True)
    out = tmp_path / "site"
    assert main(["report", "--db", str(db), "--out", str(out), "--quiet"]) == 0
    text = (out / "exp-resumed.html").read_text()
    sec = text[text.index("<h2>Reproduce</h2>"):text.index("<h2>Config</h2>")]
    assert "Warning: resumed with other software" in sec and "0.0.1" in sec
