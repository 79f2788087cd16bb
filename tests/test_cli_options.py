"""One CLI: every command's options, walked from the argparse tree, with the shared ones agreeing
(same name, default and help), one default database, results on stdout and status on stderr,
tables that fit 80 columns or say what they dropped."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from evorobo import __version__, options
from evorobo.cli import build_parser, main

HERE = Path(__file__).parent
SHARED = ("--db", "--workers", "--quiet", "--json", "--set", "--seed")
# Other spellings of the shared options that must not creep in.
SYNONYMS = ("--database", "--jobs", "-j", "--processes", "--procs", "--silent", "-q",
            "--no-progress", "--override", "--random-seed", "--rng-seed", "--as-json")
# What each command must offer (a command may offer more).
EXPECTED = {
    "run": {"--db", "--workers", "--quiet", "--json", "--set", "--seed"},
    "status": {"--db", "--json"},
    "export": {"--db", "--quiet"},
    "effort": {"--db", "--json"},
    "report": {"--db", "--quiet", "--json"},
    "reproduce": {"--db", "--workers", "--quiet", "--json"},
    "study memory": {"--db", "--workers", "--quiet", "--set", "--seed"},
    "study symmetry": {"--db", "--workers", "--quiet", "--set", "--seed"},
    "study modular": {"--db", "--workers", "--quiet", "--set", "--seed"},
    "study jefferson": {"--db", "--workers", "--quiet", "--set", "--seed"},
    "pursuit eval": {"--json", "--seed"},
    "pursuit show": {"--seed"},
    "bench run": {"--workers", "--quiet", "--json", "--seed"},
    "bench pursuit": {"--json", "--seed"},
    "bench ant": {"--json", "--seed"},
    "pursuit dt-study": {"--seed"},
    "bench scaling": {"--workers", "--json", "--set"},
}


def commands(parser=None, path=()):
    """(command words, parser) of every leaf command."""
    parser = parser or build_parser()
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield " ".join(path), parser
    for a in subs:
        for name, sub in a.choices.items():
            yield from commands(sub, (*path, name))


def option_table(parser=None) -> dict[str, dict[str, argparse.Action]]:
    return {cmd: {s: a for a in p._actions for s in a.option_strings if s not in ("-h", "--help")}
            for cmd, p in commands(parser)}


def test_every_command_is_listed_with_its_options():
    table = option_table()
    assert set(EXPECTED) <= set(table), set(EXPECTED) - set(table)
    assert len(table) >= 20  # the walk reaches nested commands (bench, study, pursuit, ...)
    for cmd, wanted in EXPECTED.items():
        missing = wanted - set(table[cmd])
        assert not missing, f"evorobo {cmd} lacks {sorted(missing)}"


def test_shared_options_agree_everywhere():
    for cmd, opts in option_table().items():
        for bad in SYNONYMS:
            assert bad not in opts, f"evorobo {cmd}: {bad} (use the shared option)"
        for flag in SHARED:
            a = opts.get(flag)
            if a is None:
                continue
            where = f"evorobo {cmd} {flag}"
            assert a.option_strings == [flag], where  # no short aliases on one command only
            if flag == "--db":
                assert a.default == options.default_db() and a.help == options.HELP["db"], where
                assert a.type is Path, where
            elif flag == "--workers":
                assert a.default == options.WORKERS == 1 and a.type is int, where
                assert a.help == options.HELP["workers"], where
            elif flag == "--quiet":
                assert isinstance(a, argparse._StoreTrueAction), where
                assert a.help == options.HELP["quiet"], where
            elif flag == "--json":
                assert isinstance(a, argparse._StoreTrueAction), where
                assert a.help.startswith(options.HELP["json"]), where
            elif flag == "--set":
                assert isinstance(a, argparse._AppendAction) and a.default == [], where
                assert a.help == options.HELP["set"] and a.metavar == "SECTION.KEY=VALUE", where
            elif flag == "--seed":
                # the default is each command's own (its presets' results depend on it); the
                # help says which
                assert a.type is int and a.help.startswith("random seed (default: "), where


def test_default_database_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("EVOROBO_DB", str(tmp_path / "elsewhere.db"))
    n = 0
    for cmd, p in commands():
        db = next((a for a in p._actions if "--db" in a.option_strings), None)
        if db is None:
            continue
        n += 1
        assert db.default == tmp_path / "elsewhere.db", cmd
        assert "$EVOROBO_DB" in p.format_help() and "results/evorobo.db" in p.format_help()
    assert n >= 9
    monkeypatch.delenv("EVOROBO_DB")
    assert options.default_db() == Path("results") / "evorobo.db"


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"evorobo {__version__}"


@pytest.mark.parametrize("argv,key", [
    (["reproduce", "--workers", "0"], "--workers"),
    (["run", str(HERE / "runs" / "ant.toml"), "--seed", "-1"], "--seed"),
    (["study", "memory", "--workers", "0"], "--workers"),
    (["study", "symmetry", "--seed", "-3"], "--seed"),
    (["study", "memory", "--set", "evolution"], "--set"),
])
def test_bad_shared_values_are_one_line_errors(argv, key, capsys, tmp_path):
    assert main([*argv, "--db", str(tmp_path / "x.db")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("evorobo: error: ") and key in err
    assert not (tmp_path / "x.db").exists()


# -- output: results on stdout, status on stderr, 80 columns ------------------------------------


def _tiny(tmp_path, name="ant-tiny", runs=2) -> list[str]:
    return [str(HERE / "runs" / "ant.toml"), "--db", str(tmp_path / "r.db"),
            "--set", f"experiment.name={name!r}".replace("'", '"'), "--runs", str(runs),
            "--set", "evolution.population=20", "--set", "evolution.generations=3"]


def test_run_json_is_the_only_stdout(tmp_path, capsys):
    assert main(["run", *_tiny(tmp_path), "--json", "--seed", "5"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)  # nothing else on stdout: the progress went to stderr
    assert out["experiment"] == "ant-tiny" and len(out["runs"]) == 2
    assert [r["seed_entropy"] for r in out["runs"]] == ["[5, 0]", "[5, 1]"]
    assert out["config_hash"] and out["created_with"]["evorobo"] == __version__
    assert "runs done" in cap.err  # the status line


def test_status_and_effort_fit_80_columns_or_say_what_they_dropped(tmp_path, capsys):
    long = "an-experiment-with-a-rather-long-descriptive-name-for-its-table"
    assert main(["run", *_tiny(tmp_path, long, runs=3), "--quiet"]) == 0
    assert capsys.readouterr().out == ""  # --quiet: nothing
    for argv in (["status"], ["effort"]):
        assert main([*argv, "--db", str(tmp_path / "r.db")]) in (0, 2)
        out = capsys.readouterr().out
        lines = [x for x in out.splitlines()  # the table's lines, not the path or the caption
                 if not x.startswith((str(tmp_path), "columns not shown"))]
        assert lines and max(map(len, lines)) <= 80, (argv, out)
        # the long name is folded onto lines of the column's width, never cut
        first = next(x.split()[0] for x in lines if x.strip().startswith(long[:10]))
        w = len(first)
        assert 10 <= w < len(long)
        assert all(long[i:i + w] in out for i in range(0, len(long), w)), out
        assert "columns not shown to fit 80" in " ".join(out.split()), argv
        assert "--json has them all" in " ".join(out.split()), argv


def test_effort_on_a_task_without_success_test_is_a_note(tmp_path, capsys):
    db = tmp_path / "p.db"
    cfg = Path(__file__).parents[1] / "examples" / "pursuit-a.toml"
    assert main(["run", str(cfg), "--db", str(db), "--runs", "1", "--quiet",
                 "--set", "evolution.population=6", "--set", "evolution.generations=1",
                 "--set", "task.trials=1", "--set", "task.t_min=2.0",
                 "--set", "task.t_max=2.0"]) == 0
    capsys.readouterr()
    assert main(["effort", "--db", str(db)]) == 0
    cap = capsys.readouterr()
    assert cap.out == "" and "no success test" in cap.err and "Traceback" not in cap.err


def test_study_defaults_share_the_database(monkeypatch, tmp_path):
    """`study memory --quick --analyse-only` looks where `reproduce --quick` wrote: one file,
    and the experiment names keep the quick and full presets apart."""
    from evorobo.studies.registry import load_study
    from evorobo.studies.reproduce import study_args
    from evorobo_studies import symmetry
    from evorobo_studies.memory import presets as memory
    from evorobo_studies.memory.plan import make_specs

    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("EVOROBO_DB", raising=False)
    p = build_parser()
    for study in ("memory", "symmetry", "modular"):
        args = p.parse_args(["study", study, "--quick"])
        assert args.db == Path("results/evorobo.db") and args.workers == 1
    assert study_args(load_study("memory"), Path("results/evorobo.db"), True, 1).db == Path(
        "results/evorobo.db")
    quick = {s["name"] for s in make_specs(memory.QUICK, "memory-quick")}
    full = {s["name"] for s in make_specs(memory.FULL, "memory")}
    sq = {s["name"] for s in symmetry.make_specs(symmetry.QUICK, "symmetry-quick")}
    sf = {s["name"] for s in symmetry.make_specs(symmetry.FULL, "symmetry")}
    assert not (quick & full) and not (sq & sf) and not ((quick | full) & (sq | sf))
    # the --set overrides rename a study's experiments so they never meet the preset's
    specs = make_specs(memory.QUICK, "memory-quick")
    over = options.study_overrides(specs, ["evolution.population=30"])
    assert all(o["name"].endswith("-evolution.population=30") for o in over)
    assert all(o["config"]["evolution"]["population"] == 30 for o in over)
    assert all(s["config"]["evolution"]["population"] == memory.QUICK.population
               for s in specs)  # the preset's specs are not changed


def test_no_hard_wrapped_lines_off_a_terminal(capsys):
    con = options.results_console()
    assert not con.is_terminal
    con.print("x" * 200)
    assert capsys.readouterr().out == "x" * 200 + "\n"


class _Stop(Exception):
    pass


@pytest.mark.parametrize("study", ["memory", "symmetry"])
def test_study_set_and_seed_reach_every_experiment(study, monkeypatch, tmp_path):
    """`--set` and `--seed` change the config of each experiment the study runs, and name it
    after them (the runner is stubbed: only the wiring is tested here)."""
    from evorobo.studies import driver

    seen = []  # both studies run their plans through the study driver

    def fake_run_specs(specs, db, workers, quiet=False, **kw):
        seen.extend(specs)
        raise _Stop

    monkeypatch.setattr(driver, "run_plan", fake_run_specs)
    with pytest.raises(_Stop):
        main(["study", study, "--quick", "--db", str(tmp_path / "s.db"), "--quiet",
              "--set", "evolution.population=12", "--seed", "4"])
    assert seen
    for s in seen:
        cfg = s["config"]
        assert cfg["evolution"]["population"] == 12 and cfg["experiment"]["seed"] == 4
        assert s["name"] == cfg["experiment"]["name"]
        assert s["name"].endswith("-evolution.population=12-experiment.seed=4")
    assert len({s["name"] for s in seen}) == len(seen)


def test_reproduce_json_is_the_only_stdout(tmp_path, monkeypatch, capsys):
    """`reproduce --json`: one JSON object on stdout; the studies' own tables go to stderr."""
    import sys

    from tests.report.small_db import make, stand_in_study

    def add_arguments(p):
        options.add_db(p)
        options.add_workers(p)
        options.add_quiet(p)
        p.add_argument("--quick", action="store_true")

    def run(args):
        print("| a study's table |")
        make(Path(args.db), only=1)
        return 0

    monkeypatch.setitem(sys.modules, "evorobo_studies.memory.study",
                        stand_in_study("memory", add_arguments, run))
    db, out = tmp_path / "r.db", tmp_path / "rep"
    assert main(["reproduce", "--quick", "--only", "memory", "--db", str(db), "--out", str(out),
                 "--json"]) == 0
    cap = capsys.readouterr()
    res = json.loads(cap.out)
    assert [s["study"] for s in res["studies"]] == ["memory"]
    assert res["studies"][0]["status"] == "done" and res["workers"] == 1
    assert "index.html" in res["report"]["pages"]
    assert "| a study's table |" in cap.err and "evorobo reproduce" in cap.err
    assert main(["reproduce", "--quick", "--only", "memory", "--db", str(db), "--out", str(out),
                 "--quiet"]) == 0
    cap = capsys.readouterr()
    assert "evorobo reproduce" not in cap.err and "| a study's table |" in cap.out


# -- a command's options declared with config.param ---------------------------------------------
def _params_parser():
    from dataclasses import dataclass

    from evorobo.config import param
    from evorobo.errors import UserError

    @dataclass(frozen=True, kw_only=True)
    class Opts:
        trials: int = param(4, min=1, max=10, help="trials")
        share: float | None = param(None, min=0.0, max=1.0, min_open=True)
        mode: str = param("fast", choices=("fast", "slow"))
        name: str = param(help="a name")
        flag: bool = param(False, help="a flag")

        def validate(self):
            if self.name == "bad":
                raise UserError("--name: not that one")

    p = argparse.ArgumentParser()
    options.add_params(p, Opts)
    return p, Opts


def test_add_params_builds_the_options_from_the_fields():
    p, opts = _params_parser()
    args = p.parse_args(["--name", "x"])
    assert vars(args) == {"trials": 4, "share": None, "mode": "fast", "name": "x", "flag": False}
    assert options.checked(opts, args) == opts(name="x")
    args = p.parse_args(["--name", "y", "--trials", "10", "--share", "1", "--mode", "slow",
                         "--flag"])
    assert options.checked(opts, args) == opts(trials=10, share=1.0, mode="slow", name="y",
                                               flag=True)
    with pytest.raises(SystemExit):  # a field without a default is a required option
        p.parse_args([])


@pytest.mark.parametrize("argv,message", [
    (["--trials", "0"], "--trials: must be >= 1, found 0"),
    (["--trials", "11"], "--trials: must be <= 10, found 11"),
    (["--share", "0"], "--share: must be > 0.0, found 0.0"),
    (["--share", "nan"], "--share: expected a finite number, found nan"),
    (["--mode", "medium"], "--mode: must be one of fast, slow; found 'medium'"),
    (["--name", "bad"], "--name: not that one"),
])
def test_checked_names_the_option(argv, message):
    from evorobo.errors import UserError

    p, opts = _params_parser()
    args = p.parse_args(["--name", "x", *argv])
    with pytest.raises(UserError) as err:
        options.checked(opts, args)
    assert str(err.value) == message


@pytest.mark.parametrize("argv,key", [
    (["bench", "ant", "--repeats", "0"], "--repeats"),
    (["bench", "ant", "--trail", "nowhere"], "nowhere"),
    (["bench", "run", "--deap-runs", "-1"], "--deap-runs"),
    (["bench", "run", "--runs", "0"], "--runs"),
    (["bench", "strategies", "--generations", "0"], "--generations"),
    (["bench", "pursuit", "--lanes", "1"], "--lanes"),
    (["bench", "pursuit", "--accuracy-trials", "0"], "--accuracy-trials"),
    (["bench", "pursuit", "--backward-speed", "2"], "--backward-speed"),
    (["pursuit", "dt-study", "--genomes", "0"], "--genomes"),
    (["pursuit", "dt-study", "--case", "C"], "--case"),
    (["pursuit", "classify", "--tree", "STOP", "--morph", "0,10,0,0,10,0", "--min-share", "2"],
     "--min-share"),
    (["ant", "eval", "--steps", str(2**31), "--programs", "-"], "--steps"),
])
def test_each_command_checks_its_declared_options(capsys, argv, key):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("evorobo: error:") and key in err and "\n" not in err


def test_a_long_error_is_one_line_cut_in_the_middle_and_a_few_paths_are_shown_whole():
    from evorobo.cli import ERROR_CHARS, _error
    from evorobo.errors import UserError

    paths = " ".join(f"/tmp/pytest-of-someone/pytest-1234/test_a_long_name_{i}0/b/helper.py"
                     for i in range(6))
    assert _error(UserError(f"changed: {paths}")) == f"changed: {paths}"
    long = "start " + "x" * 5000 + "\nend"
    shown = _error(UserError(long))
    assert "\n" not in shown and len(shown) <= ERROR_CHARS
    assert shown.startswith("start xxx") and shown.endswith("x end") and " ... " in shown
