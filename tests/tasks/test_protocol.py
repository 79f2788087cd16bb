"""The built-in tasks follow the task protocol (evorobo.tasks.protocol) exactly."""

import dataclasses
import inspect

import pytest

from evorobo.errors import UserError
from evorobo.tasks.protocol import OPTIONAL, REQUIRED, Task, _Optional, check_task
from evorobo.tasks.registry import builtin_tasks, load_task
from evorobo.tasks.resolve import build_problem, resolve_config

BUILTIN = ["ant", "pursuit", "modular"]
OUTSIDE = ["external"]  # scored outside evorobo (ask/tell): its direction is a key


def test_the_builtin_tasks_are_these():
    assert sorted(builtin_tasks()) == sorted(BUILTIN + OUTSIDE)


def test_the_external_task_conforms_and_takes_its_direction_from_a_key():
    task = load_task("external")
    check_task(task)
    assert isinstance(task, Task) and task.TaskConfig.__dataclass_params__.frozen
    assert not hasattr(task, "MAXIMIZE")
    cfg = resolve_config({"experiment": {"name": "x"},
                          "task": {"kind": "external", "maximize": False}})
    assert build_problem(cfg).maximize is False


@pytest.mark.parametrize("kind", BUILTIN)
def test_builtin_task_conforms(kind):
    task = load_task(kind)
    assert task.__name__ == f"evorobo.tasks.{kind}.task"
    check_task(task)
    assert isinstance(task, Task)
    assert dataclasses.is_dataclass(task.TaskConfig)
    assert task.TaskConfig.__dataclass_params__.frozen
    for name in REQUIRED:
        assert hasattr(task, name)
    # the optional members the built-in tasks provide (replay is still the report's)
    assert isinstance(task.MAXIMIZE, bool) and task.FITNESS_LABEL
    for cls in task.GENOME_KINDS.values():
        assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen
    assert set(OPTIONAL) >= {"GENOME_KINDS", "MAXIMIZE", "FITNESS_LABEL", "check_config"}
    # replay gets what the protocol says: the typed config, the [genome] table, genome, seed
    want = list(inspect.signature(_Optional.replay).parameters)
    assert want == ["self", "task", "genome_config", "genome", "seed"]
    assert list(inspect.signature(task.replay).parameters) == want[1:]


@pytest.mark.parametrize("kind", ["ant", "pursuit"])
def test_declared_direction_is_the_problems(kind):
    cfg = resolve_config({"experiment": {"name": "x"}, "task": {"kind": kind}})
    assert build_problem(cfg).maximize is load_task(kind).MAXIMIZE


def test_modular_direction_is_the_problems():
    pytest.importorskip("mujoco")
    cfg = resolve_config({"experiment": {"name": "x"}, "task": {"kind": "modular"},
                          "genome": {"kind": "messy"}})
    assert build_problem(cfg).maximize is load_task("modular").MAXIMIZE


class NotATask:
    TaskConfig = int  # not a dataclass
    build = staticmethod(lambda task, genome: None)


def test_check_task_refuses_what_is_not_a_task():
    with pytest.raises(TypeError, match="TaskConfig is not a dataclass"):
        check_task(NotATask())
    with pytest.raises(TypeError, match="missing TaskConfig, build"):
        check_task(object())
    with pytest.raises(UserError, match="^task.kind: .*is not a task"):
        load_task("evorobo.errors")
