"""Hostile input to `evorobo pursuit ...` and `evorobo bench pursuit`: every
probe is refused before any simulation with one line naming the option, exit status 2, no
traceback, and no file left behind."""

import pytest

from evorobo.cli import main
from evorobo.errors import UserError

EVAL = ["pursuit", "eval", "--tree", "STOP", "--morph", "0,10,0,0,10,0"]
SHOW = ["pursuit", "show", "--tree", "STOP", "--morph", "0,10,0,0,10,0"]
BENCH = ["bench", "pursuit", "--json"]
STEPS = ["0", "nan", "1e-20", "1e-15", "-0.1", "inf", "0.2", "0.03"]
SECONDS = ["inf", "1e9", "nan", "-1", "0"]
SEEDS = [str(2**64), "-1", "2**64", "1e3"]


def _refused(argv, capsys, key):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own errors (not a number at all)
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code == 2, (argv, err)
    assert err.count("\n") == 0 and "Traceback" not in err, err
    assert err.startswith("evorobo") and "error:" in err, err
    assert key in err, (key, err)
    return err


@pytest.mark.parametrize("value", STEPS)
@pytest.mark.parametrize("base", [EVAL, SHOW, BENCH], ids=["eval", "show", "bench"])
def test_bad_integration_step(base, value, capsys):
    _refused(base + ["--dt", value], capsys, "--dt")


@pytest.mark.parametrize("value", ["0", "nan", "1e-15", "A:0.03", "C:0.05", "A=0.05"])
def test_bad_rk4_step(value, capsys):
    _refused(BENCH + ["--rk4-dt", value], capsys, "--rk4-dt")


@pytest.mark.parametrize("value", SECONDS)
@pytest.mark.parametrize("base", [SHOW, BENCH], ids=["show", "bench"])
def test_bad_seconds(base, value, capsys):
    _refused(base + ["--seconds", value], capsys, "--seconds")


@pytest.mark.parametrize("value", SEEDS)
@pytest.mark.parametrize("base", [EVAL, SHOW, BENCH], ids=["eval", "show", "bench"])
def test_bad_seed(base, value, capsys):
    _refused(base + ["--seed", value], capsys, "--seed")


def test_largest_seed_is_accepted(capsys):
    assert main(EVAL + ["--seed", str(2**64 - 1), "--trials", "1", "--json"]) == 0
    assert '"seed": 18446744073709551615' in capsys.readouterr().out


@pytest.mark.parametrize("argv,key", [
    (EVAL + ["--sensor-axis", "sideways"], "--sensor-axis"),
    (EVAL + ["--target", "ghost"], "--target"),
    (EVAL + ["--integrator", "euler"], "--integrator"),
    (EVAL + ["--trials", "0"], "--trials"),
    (EVAL + ["--trials", str(10**9)], "--trials"),
    (["pursuit", "eval", "--tree", "STOP", "--morph", "nan,10,0,0,10,0"], "alpha_L"),
    (["pursuit", "eval", "--tree", "STOP", "--morph", "0,10,inf,0,10,0"], "gamma_L"),
    (BENCH + ["--target", "ghost"], "--target"),
    (BENCH + ["--sensor-axis", "up"], "--sensor-axis"),
    (BENCH + ["--cases", "A,C"], "--cases"),
    (BENCH + ["--genomes", "0"], "--genomes"),
    (BENCH + ["--repeats", "0"], "--repeats"),
    (["pursuit", "dt-study", "--integrator", "euler"], "--integrator"),
    (["pursuit", "dt-study", "--target", "ghost"], "--target"),
    (["pursuit", "dt-study", "--trials", "0"], "--trials"),
])
def test_bad_model_and_counts(argv, key, capsys):
    _refused(argv, capsys, key)


def _listing(folder):
    return sorted(p.name for p in folder.iterdir())


def test_show_out_under_a_file(tmp_path, capsys):
    f = tmp_path / "plain.txt"
    f.write_text("x")
    _refused(SHOW + ["--out", str(f / "pics")], capsys, "--out")
    _refused(EVAL + ["--trace", str(f / "t.csv")], capsys, "--trace")
    assert _listing(tmp_path) == ["plain.txt"]


def test_show_out_on_an_unwritable_location(tmp_path, capsys):
    # /proc refuses new files even to root (chmod does not stop root)
    _refused(SHOW + ["--out", "/proc/evorobo-pics"], capsys, "--out")
    _refused(EVAL + ["--trace", "/proc/evorobo-trace.csv"], capsys, "--trace")
    _refused(SHOW + ["--out", str(tmp_path / "missing" / "pics")], capsys, "--out")
    _refused(SHOW + ["--out", str(tmp_path)], capsys, "--out")  # a folder, not a prefix
    assert _listing(tmp_path) == []


def test_show_failure_midway_leaves_nothing(tmp_path, capsys, monkeypatch):
    from evorobo_studies.symmetry.analysis import pictures

    def broken(rows, arena, path, **kw):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(pictures, "animation", broken)
    _refused(SHOW + ["--out", str(tmp_path / "pics"), "--seconds", "1"], capsys, "--out")
    assert _listing(tmp_path) == []


def test_show_writes_its_three_files_and_nothing_else(tmp_path, capsys):
    assert main(SHOW + ["--out", str(tmp_path / "pics"), "--seconds", "1"]) == 0
    assert _listing(tmp_path) == ["pics-chase.gif", "pics-space.png", "pics-trajectory.png"]


@pytest.mark.parametrize("task,key", [
    ({"sensor_axis": "sideways"}, "task.sensor_axis"),
    ({"target": "ghost"}, "task.target"),
    ({"integrator": "euler"}, "task.integrator"),
    ({"dt": 1e-15}, "task.dt"),
    ({"dt": 0.03}, "task.dt"),
    ({"trials": 0}, "task.trials"),
    ({"t_max": 1e9}, "task.t_max"),
    ({"target_hold": 0}, "task.target_hold"),
])
def test_bad_task_keys_name_the_key(task, key):
    from evorobo.tasks.resolve import resolve_config

    cfg = {"experiment": {"name": "t", "seed": 1, "runs": 1},
           "task": {"kind": "pursuit", **task},
           "evolution": {"population": 8, "generations": 1}}
    with pytest.raises(UserError, match=key.replace(".", r"\.")):
        resolve_config(cfg)
