"""Config loading and validation: every bad input is a one-line UserError naming the key."""

import json

import pytest

from evorobo.config import apply_overrides, parse_value
from evorobo.errors import UserError
from evorobo.tasks.resolve import load_config, resolve_config

GOOD = """
[experiment]
seed = 3
runs = 4

[task]
kind = "ant"
steps = 100

[genome]
kind = "gp"
max_depth = 10

[evolution]
population = 50
generations = 5
"""


def write(tmp_path, text, name="exp.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_defaults_filled_in_and_json_able(tmp_path):
    cfg = load_config(write(tmp_path, GOOD), [])
    assert cfg["experiment"] == {"name": "exp", "seed": 3, "runs": 4, "description": ""}
    assert cfg["task"] == {"kind": "ant", "trail": "santafe", "steps": 100}
    assert cfg["genome"]["kind"] == "gp" and cfg["genome"]["max_depth"] == 10
    assert cfg["genome"]["max_size"] == 1000
    assert cfg["evolution"]["tournament_size"] == 7
    assert json.loads(json.dumps(cfg)) == cfg
    assert resolve_config(cfg) == cfg  # resolving is idempotent


def test_overrides(tmp_path):
    cfg = load_config(write(tmp_path, GOOD), [
        "evolution.population=20", "task.trail=johnmuir", "genome.internal_prob=0.5",
        "evolution.stop_at_success=false", "experiment.name = my run"])
    assert cfg["evolution"]["population"] == 20
    assert cfg["task"]["trail"] == "johnmuir"
    assert cfg["genome"]["internal_prob"] == 0.5
    assert cfg["evolution"]["stop_at_success"] is False
    assert cfg["experiment"]["name"] == "my run"
    assert parse_value("[1, 2]") == [1, 2] and parse_value("abc") == "abc"
    assert apply_overrides({"a": {"b": 1}}, ["a.c.d=2"]) == {"a": {"b": 1, "c": {"d": 2}}}


def test_switching_genome_kind(tmp_path):
    text = GOOD.replace('kind = "gp"\nmax_depth = 10', 'kind = "fsm"\nstates = 7')
    cfg = load_config(write(tmp_path, text), ["genome.max_states=9"])
    assert cfg["genome"] == {"kind": "fsm", "states": 7, "max_states": 9, "entry_rate": 0.02,
                             "start_rate": 0.05, "grow": 0.0, "shrink": 0.0}


@pytest.mark.parametrize("overrides, where", [
    (["evolution.populaton=3"], "evolution.populaton: unknown key"),
    (["evolution.population=abc"], "evolution.population: expected an integer"),
    (["evolution.population=2.5"], "evolution.population: expected an integer"),
    (["evolution.population=1"], "evolution.population: must be >= 2"),
    (["evolution.crossover=1.5"], "evolution.crossover: must be <= 1"),
    (["evolution.selection=lottery"], "evolution.selection: must be one of"),
    (["evolution.stop_at_success=1"], "evolution.stop_at_success: expected true or false"),
    (["genome.max_depth=-1"], "genome.max_depth: must be >= 0"),
    (["genome.init_max_depth=12"], "genome.init_max_depth: must be <= genome.max_depth"),
    (["genome.kind=tree"], "genome.kind: task 'ant' supports gp, fsm"),
    (["genome.states=4"], "genome.states: unknown key"),
    (["task.kind=nosuch"], "task.kind: unknown task 'nosuch'"),
    (["task.trail=/no/such/file"], "task.trail:"),
    (["task.steps=0"], "task.steps: must be >= 1"),
    (["taks.steps=4"], "taks: unknown section"),
    (["experiment.seed=-1"], "experiment.seed: must be >= 0"),
    (["experiment.runs=true"], "experiment.runs: expected an integer"),
    (["nodot=3"], "--set 'nodot=3': the key must look like section.key"),
    (["evolution.population"], "expected section.key=value"),
])
def test_bad_values_name_the_key(tmp_path, overrides, where):
    with pytest.raises(UserError) as exc:
        load_config(write(tmp_path, GOOD), overrides)
    msg = str(exc.value)
    assert where in msg and "\n" not in msg


def test_malformed_toml_names_the_line(tmp_path):
    p = write(tmp_path, GOOD.replace("runs = 4", "runs = = 4"))
    with pytest.raises(UserError, match=r"malformed TOML.*line 4"):
        load_config(p, [])
    with pytest.raises(UserError, match="no such config file"):
        load_config(tmp_path / "missing.toml", [])


def test_missing_task_kind_and_non_table_section(tmp_path):
    with pytest.raises(UserError, match="task.kind: missing"):
        load_config(write(tmp_path, "[task]\nsteps = 4\n"), [])
    with pytest.raises(UserError, match="genome: expected a table"):
        resolve_config({"task": {"kind": "ant"}, "genome": 3})
