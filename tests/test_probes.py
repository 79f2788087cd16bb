"""Hostile input, probe by probe: each gets one line on stderr and exit status 2 (never a
traceback, a wrong answer or a destroyed file). The pursuit probes are in
tests/tasks/pursuit/test_bad_input.py."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import pytest

from evorobo.cli import main

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "tests" / "runs" / "ant.toml"
SMALL = ["--set", "experiment.runs=1", "--set", "evolution.generations=2",
         "--set", "evolution.population=20"]


def one_line_error(capsys, rc, *needles):
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("evorobo"), err
    assert "Traceback" not in err
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def db(tmp_path):
    path = tmp_path / "r.db"
    assert main(["run", str(CONFIG), "--db", str(path), "--quiet", *SMALL]) == 0
    return path


def deep_program(depth):
    return "(progn2 move " * depth + "move" + ")" * depth


# -- ant ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("steps", ["3000000000", "0", "-5"])
def test_ant_eval_steps_out_of_range(tmp_path, capsys, steps):
    p = tmp_path / "p.txt"
    p.write_text("move\n")
    rc = main(["ant", "eval", "--programs", str(p), "--steps", steps])
    one_line_error(capsys, rc, "--steps")


def test_ant_eval_steps_not_an_integer(tmp_path, capsys):
    p = tmp_path / "p.txt"
    p.write_text("move\n")
    with pytest.raises(SystemExit) as e:
        main(["ant", "eval", "--programs", str(p), "--steps", "1e20"])
    assert e.value.code == 2
    assert "invalid int value" in capsys.readouterr().err


def test_deeply_nested_program_is_parsed_not_a_recursion_error(tmp_path, capsys):
    p = tmp_path / "deep.txt"
    p.write_text(deep_program(3000) + "\n" + deep_program(1200)[:-1] + "\n")
    rc = main(["ant", "eval", "--programs", str(p)])
    line = one_line_error(capsys, rc, "line 2", "closing progn2")
    assert len(line) < 500  # the message quotes where, not the whole input
    p.write_text(deep_program(3000) + "\n")
    assert main(["ant", "eval", "--programs", str(p), "--steps", "100"]) == 0
    assert json.loads(capsys.readouterr().out)["steps"] == 100


def test_gp_parser_round_trips_a_deep_tree():
    from evorobo.tasks.ant.programs import ANT_PSET

    code = ANT_PSET.parse(deep_program(5000))
    assert len(code) == 2 * 5000 + 1
    assert ANT_PSET.depth(code) == 5000
    assert ANT_PSET.to_text(code) == deep_program(5000)


@pytest.mark.parametrize("line,needle", [
    ('{"states":' + "[" * 3000 + "]" * 3000 + "}", "nested too deeply"),
    ('{"states": true, "action": [["move","move"]], "next": [[0,0]]}', "'states'"),
    ('{"states": 1.0, "action": [["move","move"]], "next": [[0,0]]}', "'states'"),
    ('{"action": [["move","move"]], "next": [[0,0]], "action": [["left","left"]]}',
     "duplicate key 'action'"),
])
def test_fsm_json_probes(tmp_path, capsys, line, needle):
    p = tmp_path / "f.json"
    p.write_text(line + "\n")
    one_line_error(capsys, main(["ant", "eval", "--fsm", str(p)]), "line 1", needle)


@pytest.mark.parametrize("args,needle", [
    (["--steps", "0"], "--steps"),
    (["--deap-programs", "0"], "--deap-programs"),
    (["--programs", "0"], "--programs"),
])
def test_bench_ant_bad_arguments(capsys, args, needle):
    one_line_error(capsys, main(["bench", "ant", *args]), needle)


# -- run: arguments and configs -----------------------------------------------------------------
@pytest.mark.parametrize("extra,needle", [
    (["--segment", "0"], "--segment"),
    (["--executor", "dask", "--scheduler", "not a url"], "--scheduler"),
    (["--set", "evolution.tournament_size=500"], "evolution.tournament_size"),
    (["--set", "genome.max_size=4"], "genome.max_size"),
    (["--set", "experiment.name=   "], "experiment.name"),
    (["--set", "experiment.name="], "experiment.name"),
    (["--set", 'experiment.name="a\u001b[31mred"'], "experiment.name"),
])
def test_run_refuses_bad_arguments_before_touching_the_database(tmp_path, capsys, extra,
                                                                 needle):
    path = tmp_path / "x.db"
    rc = main(["run", str(CONFIG), "--db", str(path), "--quiet", *SMALL, *extra])
    one_line_error(capsys, rc, needle)
    assert not path.exists()


@pytest.mark.parametrize("name", ["[/x]", "[link=h://e]x[/link]", "[bold]b", ":smile:",
                                  "go :thumbs_up:"])
def test_markup_in_names_and_paths_is_printed_as_written(tmp_path, name):
    path = tmp_path / f"{name.replace('/', '_')}.db"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), COLUMNS="200")
    run = subprocess.run(
        [sys.executable, "-m", "evorobo", "run", str(CONFIG), "--db", str(path), *SMALL,
         "--set", f'experiment.name="{name}"'], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert f"{name} runs" in run.stderr and path.name in run.stderr  # progress, summary
    assert "\U0001f604" not in run.stderr and "\U0001f44d" not in run.stderr  # no emoji
    status = subprocess.run([sys.executable, "-m", "evorobo", "status", "--db", str(path)],
                            capture_output=True, text=True, env=env)
    assert status.returncode == 0, status.stderr
    assert name in status.stdout and path.name in status.stdout.replace("\n", "")
    assert "\U0001f604" not in status.stdout and "\U0001f44d" not in status.stdout


def test_control_characters_in_paths_do_not_reach_the_terminal(tmp_path, capsys):
    rc = main(["status", "--db", str(tmp_path / "a\x1b]0;pwned\x07.db")])
    line = one_line_error(capsys, rc, "no such database")
    assert "\x1b" not in line and "\x07" not in line and "\\x1b" in line


# -- the database -------------------------------------------------------------------------------
def test_run_refuses_a_damaged_database(db, capsys):
    with open(db, "r+b") as f:  # break a page in the middle of the file
        size = f.seek(0, 2)
        f.seek(size // 2)
        f.write(b"\xff" * 4096)
    assert main(["status", "--db", str(db)]) == 2
    assert "damaged" in capsys.readouterr().err
    before = db.read_bytes()
    rc = main(["run", str(CONFIG), "--db", str(db), "--quiet", *SMALL,
               "--set", "experiment.name=more"])
    one_line_error(capsys, rc, "damaged")
    assert db.read_bytes() == before


def test_a_file_that_is_not_sqlite_is_refused_by_every_reader(tmp_path, capsys):
    bad = tmp_path / "notes.db"
    bad.write_text("my notes, not a database\n" * 100)
    for cmd in (["status"], ["export", "--format", "csv", "--out", str(tmp_path / "o.csv")],
                ["effort"], ["report", "--out", str(tmp_path / "site")]):
        one_line_error(capsys, main([*cmd, "--db", str(bad)]), "not an evorobo database")
        assert bad.read_text().startswith("my notes")
    assert not (tmp_path / "o.csv").exists() and not (tmp_path / "site").exists()


def test_run_db_under_a_file(tmp_path, capsys):
    (tmp_path / "f").write_text("x")
    rc = main(["run", str(CONFIG), "--db", str(tmp_path / "f" / "r.db"), "--quiet", *SMALL])
    one_line_error(capsys, rc, "not a directory")


# -- outputs never destroy inputs ---------------------------------------------------------------
def test_export_out_is_never_the_database(db, tmp_path, capsys):
    before = db.read_bytes()
    one_line_error(capsys, main(["export", "--db", str(db), "--format", "json", "--out",
                                 str(db)]), "input")
    link = tmp_path / "link.json"
    link.symlink_to(db)
    one_line_error(capsys, main(["export", "--db", str(db), "--format", "csv", "--out",
                                 str(link)]), "input")
    one_line_error(capsys, main(["export", "--db", str(db), "--format", "csv", "--out",
                                 f"{db}-wal"]), "input")
    assert db.read_bytes() == before and link.is_symlink()


def test_export_to_stdout_and_through_a_symlink(db, tmp_path, capsys):
    assert main(["export", "--db", str(db), "--format", "json", "--out", "-"]) == 0
    assert json.loads(capsys.readouterr().out)[0]["experiment"] == "ant-small"
    target = tmp_path / "real.csv"
    target.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    assert main(["export", "--db", str(db), "--format", "csv", "--out", str(link)]) == 0
    assert link.is_symlink() and target.read_text().startswith("experiment,")


@pytest.mark.parametrize("where", ["dir", "under-file", "dev-full"])
def test_export_bad_destinations(db, tmp_path, capsys, where):
    out = {"dir": tmp_path, "under-file": db / "x.csv", "dev-full": Path("/dev/full")}[where]
    if where == "dev-full" and not out.exists():
        pytest.skip("no /dev/full")
    rc = main(["export", "--db", str(db), "--format", "csv", "--out", str(out)])
    one_line_error(capsys, rc, "--out")
    assert not list(tmp_path.glob(".*.tmp"))
    if where == "dev-full":
        assert out.is_char_device()  # written into, never replaced


def test_report_never_replaces_a_folder_it_did_not_write(db, tmp_path, capsys, monkeypatch):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "pages.json").write_text("{}")  # looks like a report, but evorobo did not write it
    (mine / "thesis.tex").write_text("precious")
    one_line_error(capsys, main(["report", "--db", str(db), "--out", str(mine)]),
                   "not a report evorobo wrote")
    assert (mine / "thesis.tex").read_text() == "precious"
    # a database inside the folder: never
    site = tmp_path / "site"
    assert main(["report", "--db", str(db), "--out", str(site)]) == 0
    capsys.readouterr()
    inner = site / "r.db"
    inner.write_bytes(db.read_bytes())
    one_line_error(capsys, main(["report", "--db", str(inner), "--out", str(site)]),
                   "holds the database")
    assert inner.exists()
    monkeypatch.chdir(tmp_path)
    one_line_error(capsys, main(["report", "--db", str(db), "--out", "."]), "current folder")
    one_line_error(capsys, main(["report", "--db", str(db), "--out", ".."]), "current folder")
    assert (tmp_path / "r.db").exists()


# -- read-only media and full disks (need root to mount; skipped elsewhere) --------------------
def _mount(args) -> bool:
    if os.geteuid() != 0:
        return False
    return subprocess.run(["mount", *args], capture_output=True).returncode == 0


@contextmanager
def tmpfs(mnt: Path, size: str):
    """A tmpfs of `size` (as mount takes it: "64k") on the new folder `mnt` for the with-block;
    the test is skipped where it cannot be mounted (it needs root)."""
    mnt.mkdir()
    if not _mount(["-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mnt)]):
        pytest.skip("cannot mount a tmpfs here (needs root)")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)


@contextmanager
def read_only(src: Path, mnt: Path):
    """The folder `src` bind-mounted read-only on the folder `mnt` for the with-block; the test
    is skipped where it cannot be mounted (it needs root)."""
    if not _mount(["--bind", str(src), str(mnt)]):
        pytest.skip("cannot bind-mount here (needs root)")
    try:
        if not _mount(["-o", "remount,bind,ro", str(mnt)]):
            pytest.skip("cannot remount read-only here")
        yield mnt
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)


@pytest.fixture
def readonly_copy(db, tmp_path):
    src = tmp_path / "media"
    src.mkdir()
    (src / "r.db").write_bytes(db.read_bytes())
    mnt = tmp_path / "ro"
    mnt.mkdir()
    with read_only(src, mnt):
        yield mnt / "r.db"


def test_a_database_on_read_only_media_can_be_read(readonly_copy, tmp_path, capsys):
    ro = readonly_copy
    assert main(["status", "--db", str(ro), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["experiments"][0]["done"] == 1
    assert main(["export", "--db", str(ro), "--format", "csv", "--out",
                 str(tmp_path / "o.csv")]) == 0
    assert main(["effort", "--db", str(ro)]) in (0, 2)  # 2: no success (a note), not damage
    assert "damaged" not in capsys.readouterr().err
    assert main(["report", "--db", str(ro), "--out", str(tmp_path / "site")]) == 0
    capsys.readouterr()
    rc = main(["run", str(CONFIG), "--db", str(ro), "--quiet", *SMALL,
               "--set", "experiment.name=more"])
    one_line_error(capsys, rc, "read-only")


@pytest.fixture
def full_disk(tmp_path):
    with tmpfs(tmp_path / "full", "96k") as mnt:
        yield mnt


def test_a_full_disk_is_reported_as_a_full_disk(full_disk, db, capsys):
    rc = main(["run", str(CONFIG), "--db", str(full_disk / "r.db"), "--quiet",
               "--set", "experiment.runs=3", "--set", "evolution.generations=3",
               "--set", "evolution.population=400"])
    line = one_line_error(capsys, rc, "full")
    assert "damaged" not in line
    rc = main(["export", "--db", str(db), "--format", "json", "--out",
               str(full_disk / "big.json")])
    if rc != 0:  # the export did not fit either: a full disk again, and no debris
        one_line_error(capsys, rc, "full")
        assert not list(full_disk.glob(".*.tmp"))


@pytest.mark.parametrize("study", ["memory", "symmetry", "modular"])
def test_study_out_that_cannot_be_a_folder_is_refused_before_running(tmp_path, capsys, study):
    afile = tmp_path / "afile"
    afile.write_text("x")
    db = tmp_path / "s.db"
    for out in (afile, afile / "sub"):
        rc = main(["study", study, "--quick", "--db", str(db), "--out", str(out)])
        one_line_error(capsys, rc, "--out")
    assert afile.read_text() == "x" and not db.exists()


def test_deeply_nested_pursuit_tree(capsys):
    tree = "(IF " + "(NOT " * 1500 + "L" + ")" * 1500 + " STOP MOVE_F)"
    assert main(["pursuit", "table", "--tree", tree]) == 0
    assert json.loads(capsys.readouterr().out) == {"00": "MOVE_F", "01": "MOVE_F",
                                                   "10": "STOP", "11": "STOP"}
    one_line_error(capsys, main(["pursuit", "table", "--tree", tree[:-1]]), "bad tree")


def test_trace_to_a_device_or_a_link_never_replaces_it(tmp_path, capsys):
    base = ["pursuit", "eval", "--tree", "(IF L MOVE_F TURN_L)", "--morph", "30,20,10,30,20,10",
            "--trials", "1"]
    if Path("/dev/full").exists():
        one_line_error(capsys, main([*base, "--trace", "/dev/full"]), "--trace", "full")
        assert Path("/dev/full").is_char_device()
    real = tmp_path / "real.csv"
    real.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    assert main([*base, "--trace", str(link)]) == 0
    assert link.is_symlink() and real.read_text().startswith("time,")
    one_line_error(capsys, main([*base, "--trace", str(tmp_path)]), "--trace")
    assert not list(tmp_path.glob(".*.tmp"))


# -- configs that are not configs -------------------------------------------------------------
@pytest.mark.parametrize("kind", ["file", "set", "set-key", "dev-zero", "folder"])
def test_configs_nested_deep_or_endless_are_one_line(tmp_path, capsys, kind):
    cfg, extra = CONFIG, []
    deep = "[" * 500 + "]" * 500
    if kind == "file":
        cfg = tmp_path / "deep.toml"
        cfg.write_text(f"[task]\nkind = 'ant'\n[experiment]\nname = {deep}\n")
    elif kind == "set":
        extra = ["--set", f"experiment.name={deep}"]
    elif kind == "set-key":
        extra = ["--set", "a." * 500 + "b=1"]
    elif kind == "dev-zero":
        cfg = Path("/dev/zero")
        if not cfg.exists():
            pytest.skip("no /dev/zero")
    else:
        cfg = tmp_path
    db = tmp_path / "x.db"
    rc = main(["run", str(cfg), "--db", str(db), "--quiet", *SMALL, *extra])
    one_line_error(capsys, rc, *{"dev-zero": ["larger than"], "folder": ["folder"]}.get(
        kind, ["nested too deeply" if kind == "file" else "too deeply"]))
    assert not db.exists()


def _strict(text):
    def bad(name):
        raise AssertionError(f"{name} is not JSON")
    return json.loads(text, parse_constant=bad)


def test_non_finite_numbers_are_written_as_null(db, capsys):
    import sqlite3

    con = sqlite3.connect(db)  # a fitness of +inf (a task may score a genome so)
    con.execute("UPDATE runs SET best_fitness = 9e999")
    con.execute("UPDATE generations SET best = -9e999")
    con.commit()
    con.close()
    capsys.readouterr()
    assert main(["export", "--db", str(db), "--format", "json", "--out", "-"]) == 0
    assert _strict(capsys.readouterr().out)[0]["best_fitness"] is None
    assert main(["export", "--db", str(db), "--format", "json", "--table", "generations",
                 "--out", "-"]) == 0
    assert {r["best"] for r in _strict(capsys.readouterr().out)} == {None}
    assert main(["status", "--db", str(db), "--json"]) == 0
    assert _strict(capsys.readouterr().out)["experiments"][0]["best_median"] is None
    assert main(["run", str(CONFIG), "--db", str(db), "--quiet", "--json", *SMALL]) == 0
    out = _strict(capsys.readouterr().out)
    assert out["best_median"] is None and out["runs"][0]["best_fitness"] is None


@pytest.mark.parametrize("flag,lowest", [("--runs", 1), ("--generations", 1), ("--trials", 1),
                                         ("--population", 2)])
def test_symmetry_study_counts_name_their_own_minimum(tmp_path, capsys, flag, lowest):
    rc = main(["study", "symmetry", "--quick", "--db", str(tmp_path / "s.db"), flag,
               str(lowest - 1)])
    line = one_line_error(capsys, rc, f"{flag}: must be at least {lowest}, got {lowest - 1}")
    assert "population" not in line.replace("--population", "")


def test_jefferson_with_two_generations_writes_its_files(tmp_path, capsys):
    out = tmp_path / "j"
    assert main(["study", "jefferson", "--quick", "--generations", "2", "--quiet", "--out",
                 str(out), "--db", str(tmp_path / "j.db")]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["jefferson.json", "jefferson.md",
                                                     "jefferson_fitness.png"]
    (run,) = json.loads((out / "jefferson.json").read_text())["runs"]
    assert run["generations_run"] == 2 and len(run["generations"]) == 2
