"""The baseline study as a `Study` (`evorobo.studies.protocol`): what the CLI knows of it
(`STUDY`, the entry point), its options and `run` (the validation on the study driver, or with
`--power` the powered comparison, `power`), and its recipe for the driver (`RECIPE`)."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from evorobo.studies import driver
from evorobo.studies.protocol import Study
from evorobo_studies.baseline import plan
from evorobo_studies.baseline.presets import PRESETS, VALIDATION_SEED


def _with_runs(vp, runs: int):
    return dataclasses.replace(vp, koza_runs=runs, study_gp_runs=runs, fsm_runs=runs,
                               deap_runs=min(vp.deap_runs, runs))


def _configure(vp, args: argparse.Namespace):
    from evorobo.errors import UserError

    n = getattr(args, "deap_runs", None)
    if n is None:
        return vp
    if not 0 <= n <= vp.koza_runs:
        raise UserError(f"--deap-runs: must be in 0..{vp.koza_runs}, got {n}")
    return dataclasses.replace(vp, deap_runs=n)


def _deap(args: argparse.Namespace, vp, db: Path, workers: int) -> dict:
    """DEAP's runs after evorobo's (resumed from their JSON lines), timed."""
    import time

    from evorobo_studies.baseline.analysis import run_deap

    if not vp.deap_runs:
        return {}
    t0 = time.perf_counter()
    run_deap(db, vp.deap_runs, workers)
    return {"deap_seconds": round(time.perf_counter() - t0, 1)}


def _record(result: dict, ran: driver.Ran) -> None:
    result["timing"] = ({} if ran.seconds is None
                        else {"evorobo_seconds": round(ran.seconds, 1), **ran.extra})


def _files(result: dict) -> dict[str, str]:
    from evorobo.options import dumps

    return {"validation.json": dumps(result, indent=1), "validation.md": result["markdown"]}


def _lines(result: dict, out: Path, con) -> None:
    print(result["markdown"])


def _analyse(db: Path, specs: list[dict], vp, out: Path) -> dict:
    from evorobo_studies.baseline.analysis import analyse_validation

    return analyse_validation(db, specs, vp, out)


RECIPE = driver.Recipe(name="memory-validation", prefix="memval", title="memory validation",
                     presets=PRESETS, plan=plan.validation_specs, analyse=_analyse,
                     files=_files, lines=_lines, record=_record, with_runs=_with_runs,
                     configure=_configure, extra=_deap, say_seconds=False)
"""The study for the driver: experiments `memval[-quick]-*`, files in
`memory-validation[-quick]/` next to the database."""


class BaselineStudy(Study):
    """`evorobo study baseline` (no report page: its experiments are the memory study's
    baseline, shown with the generic tables)."""

    def add_arguments(self, p: argparse.ArgumentParser) -> None:
        """The driver's options, `--deap-runs`, and `--power` with its own."""
        driver.add_options(p, RECIPE, quick="a small version (a few runs of each, no DEAP)",
                           runs="runs of each experiment (DEAP's at most as many; with --power: "
                                "evorobo's, default 200)",
                           seed=VALIDATION_SEED)
        p.add_argument("--deap-runs", type=int, default=None,
                       help="DEAP runs (default 100; 0 in quick mode; with --power: 200, DEAP's "
                            "own initialisation)")
        p.add_argument("--power", action="store_true",
                       help="instead: evorobo against DEAP at Koza's settings and 600 steps, with "
                            "power (P(M, 50) by two one-sided tests, food, the initialisations "
                            "and DEAP's crossover rule crossed); its files in memory-power/")
        p.add_argument("--cross-runs", type=int, default=None,
                       help="with --power: DEAP runs with evorobo's initialisation (default 200)")
        p.add_argument("--margin", type=float, default=None,
                       help="with --power: the equivalence margin of P(M, 50) (default 0.05)")
        p.add_argument("--deap-evaluator", choices=("kernel", "deap"), default=None,
                       help="with --power: who scores DEAP's trees: kernel (evorobo's ant kernel, "
                            "the default: the same food, about 4 times cheaper) or deap (its "
                            "Python ant)")

    def run(self, args: argparse.Namespace) -> int:
        """`evorobo study baseline` (the same as `evorobo study memory --validate`); with `--power`
        the powered comparison (`power`)."""
        from evorobo.errors import UserError

        if getattr(args, "power", False):
            from evorobo_studies.baseline.power.analysis import RECIPE as POWER

            return driver.drive(POWER, args)
        for flag in ("cross_runs", "margin", "deap_evaluator"):
            if getattr(args, flag, None) is not None:
                raise UserError(f"--{flag.replace('_', '-')}: only with --power")
        return driver.drive(RECIPE, args)


STUDY = BaselineStudy(
    "baseline",
    "the memory study's GP baseline: Koza's 1992 settings in evorobo and DEAP, and the study's "
    "GP at 400 and 600 steps", order=50)
"""The baseline study (the `evorobo.studies` entry point `baseline`)."""
