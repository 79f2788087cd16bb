"""The callback contract (`evorobo.evolve.callbacks`): what a callback gets, how it stops a run,
what is refused, and how its errors are named."""

import math

import pytest

import evorobo
from evorobo.errors import UserError
from evorobo.evolve import callbacks as cbs
from evorobo.loggers.base import safe_name, scalars

INFO = cbs.RunInfo("e", 0, 3, 40, 0.5, False)
REC = {"generation": 3, "evaluations": 40, "best": 0.5, "mean": float("nan"), "median": 1,
       "worst": 2.0, "mean_size": 3.0, "success": 0, "metrics": {"sigma": 0.25, "x": math.nan},
       "best_genome": [0.1], "best_text": "[0.1]"}


def test_the_record_is_the_stored_form():
    rec = cbs.stored_record(REC)
    assert rec == {"generation": 3, "evaluations": 40, "best": 0.5, "mean": None, "median": 1.0,
                   "worst": 2.0, "mean_size": 3.0, "success": False,
                   "metrics": {"sigma": 0.25, "x": None}}
    assert scalars(rec) == {"best": 0.5, "median": 1.0, "worst": 2.0, "evaluations": 40.0,
                            "sigma": 0.25}
    assert scalars({**rec, "metrics": {"best": 1.0}})["strategy/best"] == 1.0


def test_stop_returns_and_every_callback_is_called():
    seen = []

    def a(record, run):
        seen.append("a")
        record["best"] = 99.0  # a callback's changes never reach the next one
        return evorobo.Stop

    def b(record, run):
        seen.append(("b", record["best"], run.generation))
        return evorobo.Stop("because")

    stop = cbs.call((a, b), cbs.stored_record(REC), INFO)
    assert isinstance(stop, evorobo.Stop) and seen == ["a", ("b", 0.5, 3)]
    assert cbs.call((lambda r, s: None,), cbs.stored_record(REC), INFO) is None
    with pytest.raises(AttributeError):
        INFO.generation = 4  # read-only


def test_refused_and_failing_callbacks_are_named():
    def boom(record, run):
        raise ValueError("no such\nkey")

    with pytest.raises(cbs.CallbackError, match=r"^callback 'boom' raised ValueError: no such "
                                                r"key$"):
        cbs.call((boom,), cbs.stored_record(REC), INFO)
    with pytest.raises(cbs.CallbackError, match=r"returned 1: return None to go on"):
        cbs.call((lambda r, s: 1,), cbs.stored_record(REC), INFO)
    for bad, said in ((print, "a list of callables, found builtin_function_or_method"),
                      ("f", "a list of callables, found str"), ([1], "1 is not callable"),
                      (5, "a list of callables, found int")):
        with pytest.raises(UserError, match=f"^callbacks: {said}"):
            cbs.check(bad)
    assert cbs.check(None) == () and cbs.check([print]) == (print,)


def test_best_so_far_follows_the_direction():
    assert cbs.better(None, 2.0, False) == 2.0 and cbs.better(2.0, 3.0, False) == 2.0
    assert cbs.better(2.0, 3.0, True) == 3.0 and cbs.better(2.0, math.nan, True) == 2.0
    assert cbs.better(None, None, True) is None and cbs.better(2.0, 1.0, None) == 1.0


def test_a_folder_per_experiment_name():
    assert safe_name("reach-1.b_c") == "reach-1.b_c"
    a, b = safe_name("a/b"), safe_name("a:b")
    assert a.startswith("a_b-") and b.startswith("a_b-") and a != b
    assert "/" not in safe_name("../x") and not safe_name("..").startswith(".")
