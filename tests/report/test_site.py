"""The static report: escaping, structure, bad input, `reproduce` with a failing study."""

from __future__ import annotations

import json
import re
import sqlite3
import sys
from pathlib import Path

import pytest

from evorobo.cli import main
from evorobo.report import html
from evorobo.report.svg import line_chart
from tests.report.small_db import HOSTILE, make, stand_in_study


@pytest.fixture
def built(small_site):
    return small_site


def test_json_script_cannot_close_its_element():
    s = html.json_script("x", {"a": "</script><script>alert(1)</script>", "b": "<!--&"})
    inner = s[len('<script type="application/json" id="x">'):-len("</script>")]
    assert "<" not in inner and ">" not in inner and "&" not in inner
    assert json.loads(inner) == {"a": "</script><script>alert(1)</script>", "b": "<!--&"}


def test_esc_and_svg_escape_text():
    assert html.esc('<a href="x">&') == "&lt;a href=&quot;x&quot;&gt;&amp;"
    svg = line_chart([{"label": HOSTILE, "x": [0, 1], "y": [1.0, 2.0]}], HOSTILE, "<x>", "<y>")
    assert "<script>" not in svg and "&lt;script&gt;" in svg


def test_pages_and_links(built):
    db, out, names = built
    pages = json.loads((out / "pages.json").read_text())["pages"]
    assert pages[0] == "index.html"
    assert {"study-memory.html", "study-symmetry.html", "study-modular.html",
            "compare.html"} <= set(pages)
    assert sum(p.startswith("exp-") for p in pages) == len(names)
    for p in pages:
        assert re.fullmatch(r"[a-z0-9-]+\.html", p), p  # safe names only
        text = (out / p).read_text()
        for ref in re.findall(r'(?:href|src)="([^"#?]+)', text):
            assert (out / ref).exists(), f"{p}: broken link {ref}"
        assert "http://" not in text.replace('xmlns="http://www.w3.org/2000/svg"', "")
        assert "https://" not in text


def test_hostile_strings_are_escaped(built):
    _, out, _ = built
    found = 0
    for f in out.glob("*.html"):
        text = f.read_text()
        assert "<script>alert" not in text and "<img src=x" not in text, f.name
        found += "&lt;script&gt;alert(1)&lt;/script&gt;" in text
    assert found >= 2  # the index and the experiment's own page
    for f in (out / "figures").glob("*.svg"):
        assert "<script>" not in f.read_text()


def test_experiment_page_has_curves_runs_elites_config_replay(built):
    _, out, _ = built
    text = (out / "exp-memory-quick-santafe-gp.html").read_text()  # page named by its slug
    for part in ("Fitness over generations", "<h2>Runs</h2>", "Final elites", "<h2>Config</h2>",
                 'data-kind="ant"', "higher is better"):
        assert part in text
    svg = (out / "figures" / "chart-memory-quick-santafe-gp-fitness.svg").read_text()
    # two single runs, the median and the median population mean; one quartile band
    assert svg.count("<polyline") == 4 and svg.count('class="band"') == 1
    assert "fitness (higher is better)" in svg


def test_index_lists_every_study_and_problem(built):
    _, out, names = built
    text = (out / "index.html").read_text()
    for title in ("Memory", "Symmetry", "Modular"):
        assert title in text
    # the memory analysis needs its whole design, which this tiny database lacks: said plainly
    assert "memory study" in text and "not there yet" in text
    assert "modular-plane-tiny" in text


def test_bad_databases(tmp_path, capsys):
    foreign = tmp_path / "foreign.db"
    con = sqlite3.connect(foreign)
    con.execute("CREATE TABLE t (x)")
    con.commit()
    con.close()
    text = tmp_path / "text.db"
    text.write_text("hello")
    for db, words in ((tmp_path / "none.db", "no such database"),
                      (foreign, "not an evorobo database"), (text, "not an evorobo database")):
        out = tmp_path / "site"
        assert main(["report", "--db", str(db), "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and words in err and "Traceback" not in err
        assert not out.exists()


def test_reproduce_goes_on_when_a_study_fails(tmp_path, monkeypatch, capsys):
    """A study that raises, and one that is missing, are reported; the report is still written."""
    from evorobo.studies import reproduce

    calls = []

    def fake(name, fail):
        def add_arguments(p):
            p.add_argument("--quick", action="store_true")
            p.add_argument("--db")
            p.add_argument("--workers", type=int)

        def run(args):
            calls.append((name, args.quick, args.db, args.workers))
            if fail:
                raise RuntimeError("boom")
            if name == "memory":
                make(tmp_path / "r.db", only=1)
            return 0

        return stand_in_study(name, add_arguments, run, "a stand-in study")

    monkeypatch.setitem(sys.modules, "evorobo_studies.memory.study", fake("memory", False))
    monkeypatch.setitem(sys.modules, "evorobo_studies.symmetry.study", fake("symmetry", True))
    monkeypatch.setitem(sys.modules, "evorobo_studies.modular.study", None)  # import fails
    monkeypatch.setattr(reproduce, "study_order", lambda: ("memory", "symmetry", "modular"))
    db, out = tmp_path / "r.db", tmp_path / "rep"
    rc = reproduce.reproduce(db, out, quick=True, workers=1)
    cap = capsys.readouterr()
    text = cap.out + cap.err  # the status lines are on stderr
    assert rc == 1
    assert calls[0] == ("memory", True, str(db), 1) and calls[1][0] == "symmetry"
    assert "symmetry: failed" in text and "boom" in text and "modular: missing" in text
    index = (out / "index.html").read_text()
    assert "study symmetry failed" in index and "study modular missing" in index


def test_reproduce_refuses_a_foreign_db_before_running(tmp_path, capsys):
    bad = tmp_path / "x.db"
    bad.write_text("not sqlite")
    assert main(["reproduce", "--db", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "not an evorobo database" in capsys.readouterr().err


def test_reproduce_resumes_what_is_done(tmp_path, monkeypatch, capsys):
    """A second `reproduce` finds the runs done: no new segment is computed."""
    from evorobo.runs.store import Store
    from evorobo.studies import reproduce

    def add_arguments(p):
        p.add_argument("--quick", action="store_true")
        p.add_argument("--db")
        p.add_argument("--workers", type=int)

    def run(args):
        make(Path(args.db), only=1)
        return 0

    monkeypatch.setitem(sys.modules, "evorobo_studies.memory.study",
                        stand_in_study("memory", add_arguments, run))
    db, out = tmp_path / "r.db", tmp_path / "rep"
    assert reproduce.reproduce(db, out, quick=True, workers=1, only=["memory"]) == 0
    with Store(db) as s:
        first = len(s.segments())
    assert first > 0
    assert reproduce.reproduce(db, out, quick=True, workers=1, only=["memory"]) == 0
    with Store(db) as s:
        assert len(s.segments()) == first
    assert (out / "index.html").exists()


def test_reproduce_bad_arguments(tmp_path, capsys):
    assert main(["reproduce", "--only", "nope", "--db", str(tmp_path / "x.db")]) == 2
    assert "--only" in capsys.readouterr().err
    assert main(["reproduce", "--workers", "0", "--db", str(tmp_path / "x.db")]) == 2
    assert "--workers" in capsys.readouterr().err
    assert not (tmp_path / "x.db").exists()


def test_out_folder_that_is_not_a_report_is_left_alone(tmp_path, capsys):
    db = tmp_path / "one.db"
    make(db, only=1)
    other = tmp_path / "mine"
    other.mkdir()
    (other / "thesis.tex").write_text("precious")
    assert main(["report", "--db", str(db), "--out", str(other)]) == 2
    assert "not a report evorobo wrote" in capsys.readouterr().err
    assert (other / "thesis.tex").read_text() == "precious"
    afile = tmp_path / "file"
    afile.write_text("x")
    assert main(["report", "--db", str(db), "--out", str(afile)]) == 2
    # a previous report is replaced as a whole (nothing stale stays)
    out = tmp_path / "rep"
    assert main(["report", "--db", str(db), "--out", str(out)]) == 0
    (out / "stale.html").write_text("old")
    assert main(["report", "--db", str(db), "--out", str(out)]) == 0
    assert not (out / "stale.html").exists() and (out / "index.html").exists()
    assert not list(tmp_path.glob(".rep.*"))  # no staging folder left behind


def test_empty_database_gives_a_report_that_says_so(tmp_path):
    from evorobo.runs.store import Store

    Store(tmp_path / "e.db", create=True).close()
    out = tmp_path / "rep"
    assert main(["report", "--db", str(tmp_path / "e.db"), "--out", str(out)]) == 0
    index = (out / "index.html").read_text()
    assert "0 experiments" in index and "holds no experiments yet" in index
    assert "No results yet" not in index and "<table" not in index
    # no page for a study with no experiment here: the index names each, with its command
    assert not list(out.glob("study-*.html"))
    assert "study-" not in index and "<code>evorobo study memory" in index
    assert "nothing to compare" in (out / "compare.html").read_text()
    assert not list((out / "figures").iterdir())  # no chart drawn without data
