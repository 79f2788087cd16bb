"""The baseline study's DEAP twin (`evorobo_studies.baseline.analysis.deap_koza`): a run is
the same run again."""

import pytest


def test_deap_koza_run_is_reproducible():
    pytest.importorskip("deap")
    from evorobo_studies.baseline.analysis.deap_koza import run

    small = {"population": 30, "generations": 3}
    a = run("santafe", 400, 1, 0, small)
    b = run("santafe", 400, 1, 0, small)
    assert (a["first_success"], a["best"], a["generations_run"]) == (
        b["first_success"], b["best"], b["generations_run"])
    assert a["generations_run"] == 3 and 0 < a["best"] < 89
