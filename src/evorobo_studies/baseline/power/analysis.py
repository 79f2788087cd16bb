"""The powered comparison of evorobo's GP with DEAP's at Koza's (1992) settings on Santa Fe at
600 steps, where about 13 % of runs succeed (docs/memory-study.md, "evorobo against DEAP, with
power"). `evorobo study baseline --power`.

Six experiments, 51 generations each, population 500, seed 1992:

- evorobo at Koza's settings (`plan.koza_config`: its first runs are the validation's);
- the same with DEAP's initialisation (`genome.init_depths = "random"`: each tree draws its
  depth and method, as `genHalfAndHalf` does);
- the same with DEAP's crossover points (`genome.crossover_points = "deap"`: its
  `cxOnePointLeafBiased`, never the root, nothing crossed where a parent lacks the drawn kind),
  and with both DEAP's crossover points and its initialisation;
- DEAP at Koza's settings (`analysis.deap_koza`), its own `genHalfAndHalf`;
- DEAP with evorobo's initialisation (`analysis.deap_koza`'s `init = "ramped"`).

The evorobo runs go to the results store, DEAP's to a JSON-lines file beside it (one line per
run, so an interrupted command resumes). The analysis (`power.report`) tests P(M, 50) for
equivalence within a margin (`evorobo.stats.equivalence`), compares the food eaten, and reads
the initialisation and crossover crosses against the plain comparison.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

from evorobo.studies import driver
from evorobo_studies.baseline.plan import koza_config
from evorobo_studies.baseline.presets import VALIDATION_SEED


@dataclass(frozen=True)
class PowerParams:
    """`runs` evorobo runs per experiment, `deap_runs` DEAP runs with its own initialisation,
    `cross_runs` with evorobo's; equivalence margin and level of the TOST; DEAP's evaluator
    ("kernel": evorobo's ant kernel scores DEAP's trees, the same food; "deap": its Python
    ant)."""

    runs: int = 200
    deap_runs: int = 200
    cross_runs: int = 200
    steps: int = 600
    margin: float = 0.05
    alpha: float = 0.05
    level: float = 0.95
    z: float = 0.99
    evaluator: str = "kernel"
    population: int = 500
    generations: int = 51
    seed: int = VALIDATION_SEED
    checkpoints: tuple[int, ...] = (0, 10, 20, 30, 40, 50)


POWER = PowerParams()
POWER_QUICK = PowerParams(runs=4, deap_runs=2, cross_runs=2, population=60, generations=6,
                          checkpoints=(0, 5))
PRESETS = driver.Presets(full=POWER, quick=POWER_QUICK)

# kind -> (label, DEAP's init or None for evorobo, evorobo's init_depths)
KINDS = {
    "evorobo": ("evorobo, Koza settings", None, "ramped"),
    "evorobo-deapinit": ("evorobo with DEAP's initialisation", None, "random"),
    "evorobo-deapcx": ("evorobo with DEAP's crossover", None, "ramped"),
    "evorobo-deapboth": ("evorobo with DEAP's crossover and initialisation", None, "random"),
    "deap": ("DEAP, Koza settings", "deap", None),
    "deap-ramped": ("DEAP with evorobo's initialisation", "ramped", None),
}


# the evorobo kinds with DEAP's crossover points (`genome.crossover_points = "deap"`)
DEAP_CX = ("evorobo-deapcx", "evorobo-deapboth")
EVOROBO_KINDS = ("evorobo", "evorobo-deapinit", *DEAP_CX)


def _suffix(kind: str) -> str:
    return {"evorobo": "", "evorobo-deapinit": "-deapinit", "evorobo-deapcx": "-deapcx",
            "evorobo-deapboth": "-deapboth", "deap": "", "deap-ramped": "-ramped"}[kind]


def plan(pp: PowerParams, prefix: str = "mempow") -> list[dict]:
    """The four evorobo experiments (the DEAP ones are `deap_specs`)."""
    specs = []
    for kind in EVOROBO_KINDS:
        name = f"{prefix}-santafe-koza-{pp.steps}{_suffix(kind)}"
        cfg = koza_config(name, pp.steps, pp.runs, pp.seed)
        cfg["evolution"].update(population=pp.population, generations=pp.generations)
        if KINDS[kind][2] != "ramped":
            cfg["genome"]["init_depths"] = KINDS[kind][2]
        if kind in DEAP_CX:
            cfg["genome"]["crossover_points"] = "deap"
        specs.append({"name": name, "label": KINDS[kind][0], "kind": kind, "config": cfg})
    return specs


def deap_specs(pp: PowerParams, prefix: str, seed: int | None = None) -> list[dict]:
    """DEAP's two experiments: name, label, init and runs."""
    out = []
    for kind, runs in (("deap", pp.deap_runs), ("deap-ramped", pp.cross_runs)):
        out.append({"name": f"{prefix}-deap-koza-{pp.steps}{_suffix(kind)}"
                            + ("" if seed in (None, pp.seed) else f"-seed={seed}"),
                    "label": KINDS[kind][0], "kind": kind, "init": KINDS[kind][1],
                    "runs": runs, "seed": pp.seed if seed is None else seed})
    return out


def deap_path(db: Path) -> Path:
    """The DEAP runs' JSON lines: beside the database."""
    return Path(db).with_name(Path(db).stem + "-deap-power.jsonl")


def _setup(spec: dict, pp: PowerParams) -> dict:
    return {"steps": pp.steps, "seed": spec["seed"], "init": spec["init"],
            "population": pp.population, "generations": pp.generations}


def read_deap(path: Path) -> list[dict]:
    """Every stored DEAP run. A last line cut short (the command killed while writing it) is
    left out, its run done again; an unreadable line before it is a damaged file."""
    from evorobo.errors import UserError

    if not path.exists():
        return []
    lines = path.read_text().splitlines()
    out = []
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            if i == len(lines) - 1:
                continue
            raise UserError(f"{path}: damaged file (line {i + 1} is not JSON)") from None
    return out


def _stored(recs: list[dict], spec: dict, pp: PowerParams, path: Path) -> dict[int, dict]:
    from evorobo.errors import UserError

    want = _setup(spec, pp)
    done = {}
    for r in recs:
        if r.get("experiment") != spec["name"]:
            continue
        got = {k: r.get(k) for k in want}
        if got != want:
            raise UserError(f"{path}: run {r.get('index')} of {spec['name']} was made with "
                            f"{got}, not {want}: move the file away or use another --db")
        done[int(r["index"])] = r
    return done


def _mend(path: Path) -> None:
    """Drop a last line cut short, so that new lines start on a line of their own."""
    if path.exists() and path.stat().st_size:
        text = path.read_text()
        if not text.endswith("\n"):
            keep = text[:text.rfind("\n") + 1]
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text(keep)
            tmp.replace(path)


def run_deap(db: Path, pp: PowerParams, prefix: str, workers: int, quiet: bool,
             seed: int | None = None) -> dict:
    """DEAP's runs not yet stored, one JSON line each as it ends; returns their CPU seconds and
    wall seconds by experiment."""
    import time

    from rich.console import Console
    from rich.progress import Progress

    from evorobo_studies.baseline.analysis.deap_koza import run_batch

    path = deap_path(db)
    path.parent.mkdir(parents=True, exist_ok=True)
    _mend(path)
    recs = read_deap(path)
    params = {"population": pp.population, "generations": pp.generations}
    timing = {}
    with Progress(disable=quiet, console=Console(stderr=True)) as progress, \
            path.open("a") as f:
        for spec in deap_specs(pp, prefix, seed):
            done = _stored(recs, spec, pp, path)
            todo = [i for i in range(spec["runs"]) if i not in done]
            if not todo:
                continue
            task = progress.add_task(f"{spec['label']} ({len(done)} stored)", total=len(todo))
            t0 = time.perf_counter()

            def keep(r, spec=spec, task=task):
                f.write(json.dumps({"experiment": spec["name"], **_setup(spec, pp),
                                    "evaluator": pp.evaluator, **r}) + "\n")
                f.flush()
                progress.advance(task)

            run_batch("santafe", pp.steps, spec["seed"], spec["runs"], workers=workers,
                      done=done, on_result=keep, params=params, init=spec["init"],
                      evaluator=pp.evaluator)
            timing[spec["name"]] = {"runs": len(todo),
                                    "wall_seconds": round(time.perf_counter() - t0, 1)}
    return timing


# -- the command's pieces (the driver's Study) ------------------------------------------------


def configure(pp: PowerParams, args: argparse.Namespace) -> PowerParams:
    """`--deap-runs`, `--cross-runs`, `--margin`, `--deap-evaluator`; `--set` is refused (the
    DEAP runs could not follow it); DEAP must be installed when it has runs to do."""
    from evorobo.errors import UserError

    if getattr(args, "set", None):
        raise UserError("--set: --power compares fixed settings in evorobo and DEAP; it takes "
                        "--runs, --deap-runs, --cross-runs, --margin and --seed only")
    changes = {}
    for flag, key in (("deap_runs", "deap_runs"), ("cross_runs", "cross_runs")):
        v = getattr(args, flag, None)
        if v is not None:
            if v < 0:
                raise UserError(f"--{flag.replace('_', '-')}: must be >= 0, got {v}")
            changes[key] = v
    m = getattr(args, "margin", None)
    if m is not None:
        if not 0 < m < 1:
            raise UserError(f"--margin: must be in (0, 1), got {m}")
        changes["margin"] = m
    ev = getattr(args, "deap_evaluator", None)
    if ev is not None:
        changes["evaluator"] = ev
    pp = dataclasses.replace(pp, **changes)
    if (pp.deap_runs or pp.cross_runs) and not args.analyse_only:
        try:
            import deap  # noqa: F401
        except ImportError:
            raise UserError("DEAP is not installed (pip install 'evorobo[bench]'), or use "
                            "--deap-runs 0 --cross-runs 0") from None
    return pp


def _extra(args: argparse.Namespace, pp: PowerParams, db: Path, workers: int) -> dict:
    prefix = RECIPE.experiment_prefix(args.quick)
    return {"deap": run_deap(db, pp, prefix, workers, args.quiet, getattr(args, "seed", None))}


def _analyse(db: Path, specs: list[dict], pp: PowerParams, out: Path) -> dict:
    from evorobo_studies.baseline.power.report import analyse

    prefix = specs[0]["name"].split("-santafe-")[0]
    seed = int(specs[0]["config"]["experiment"]["seed"])
    return analyse(db, specs, deap_specs(pp, prefix, seed), read_deap(deap_path(db)), pp, out)


def _record(result: dict, ran: driver.Ran) -> None:
    result["timing"] = ({} if ran.seconds is None
                        else {"evorobo_wall_seconds": round(ran.seconds, 1), **ran.extra})


def _files(result: dict) -> dict[str, str]:
    from evorobo.options import dumps

    return {"power.md": result["markdown"], "power.json": dumps(result, indent=1)}


def _lines(result: dict, out: Path, con) -> None:
    print(result["markdown"])


def _with_runs(pp: PowerParams, runs: int) -> PowerParams:
    return dataclasses.replace(pp, runs=runs)


RECIPE = driver.Recipe(name="memory-power", prefix="mempow", title="evorobo against DEAP",
                     presets=PRESETS, plan=plan, analyse=_analyse, files=_files, lines=_lines,
                     record=_record, with_runs=_with_runs, configure=configure, extra=_extra,
                     say_seconds=False)
"""`evorobo study baseline --power`: experiments `mempow[-quick]-*`, files in
`memory-power[-quick]/` next to the database."""
