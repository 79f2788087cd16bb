"""One driver for every study: the shared options, the overrides, running the plan, the output
files, the console lines and the report page's frame.

A study is a package `evorobo.studies.NAME` (or any package registered in the `evorobo.studies`
entry-point group) made of small modules, each with one job:

- `presets.py`: the study's parameters, a frozen dataclass with `runs` and `seed` fields, and
  its `Presets(full=..., quick=...)`;
- `plan.py`: `plan(params, prefix) -> specs`, the experiments: one dict per experiment with
  `name` (the experiment's name, starting with `prefix`), `label` (for the progress bar) and
  `config` (the raw config a batch run takes), plus whatever the analysis wants to know;
- `analysis.py`: `analyse(db, specs, params, out) -> result`, from the store to a JSON-able
  dict (its figures written into `out`, their paths in `result["figures"]`), and
  `files(result) -> {file name: text}`, what the result is written as;
- `page.py` (optional): `content(result, label) -> PageContent`, a result as the contents of
  a report page (`evorobo.studies.protocol.PageContent`);
- `__init__.py`: the members of the study protocol (`evorobo.studies.protocol`: `HELP`,
  `add_arguments`, `run`, and for a page `TITLE`, `PREFIXES`, `report_page`), built here from
  one `Recipe` (in `study.py` when the page module needs it too, which keeps imports acyclic):

      RECIPE = driver.Recipe(name="tiny", title="tiny study", presets=presets.PRESETS,
                           plan=plan.plan, analyse=analysis.analyse, files=analysis.files)

      def add_arguments(p):
          driver.add_options(p, RECIPE, quick="...", runs="...")

      def run(args):
          return driver.drive(RECIPE, args)

      def report_page(db, names, data, figdir):
          return driver.report_page(RECIPE, page.content, db, names, data, figdir)

`drive` is the whole command: the preset (`--quick`, `--runs`, the study's own options through
`Recipe.configure`), the checks (`--workers`, `--seed`), the plan with `--set` and `--seed`
applied to every experiment (each renamed after them: `options.study_overrides`), the batch
runner (resuming what the database holds), an optional step after it (`Recipe.extra`), the
analysis (a damaged database is a one-line error), the output files (written together or not
at all, next to the database in `NAME[-quick]/` unless `--out` says otherwise) and the study's
lines on stdout, closed by the line naming the files. `report_page` gives a study its
report page: the analysis of each preset found in the database, into a temporary folder, its
figures copied into the report, its result turned into page content by `page.content`. It is
`study_page`, the frame of every study page, on one `Found` per preset: a page that analyses
something else (a group of settings, each experiment) lists its own `Found`s, and its module
says only what a result is shown as (`content`, and `figures`, `table`, `more` where it has
them); the frame owns the loop, the temporary folder, a failed analysis (`failed`: the error
and the generic table) and the replays.

A study whose command does more than one plan (several variants, a second mode) uses the
pieces on their own: `add_options` (its own options placed among the shared ones with
`before`), `preset`, `overridden`, `run_plan`, `analysed`, `write_files`. docs/tutorial.md
section 9 builds a study with `drive` in three files; `evorobo_studies.memory` is a full one;
`evorobo_studies.symmetry` (variants, `--illuminate`) and `evorobo_studies.modular` (its own
command line, one task run and analysed after the other) use the pieces.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from evorobo import options

__all__ = ["Presets", "Ran", "Recipe", "add_options", "drive", "overridden", "run_plan",
           "analysed", "write_files", "Found", "failed", "study_page", "report_page", "preset",
           "preset_result"]


@dataclass(frozen=True)
class Presets:
    """A study's two presets: `full` (the study as published) and `quick` (minutes)."""

    full: Any
    quick: Any


@dataclass(frozen=True)
class Ran:
    """What `drive` ran: seconds of runs (None with `--analyse-only`), workers, the extra step's
    own record (`Recipe.extra`) and the output folder."""

    seconds: float | None
    workers: int
    extra: dict
    out: Path


def _with_runs(params, runs: int):
    return dataclasses.replace(params, runs=runs)


def _record(result: dict, ran: Ran) -> None:
    result["seconds_running"] = None if ran.seconds is None else round(ran.seconds, 1)
    result["workers"] = ran.workers


def _no_lines(result: dict, out: Path, console) -> None:
    return None


@dataclass(frozen=True)
class Recipe:
    """What the driver needs of a study: its recipe (presets, plan, analysis and the hooks).

    Args:
        name: the experiments' prefix and the default output folder (`-quick` appended for the
            quick preset), e.g. "memory".
        title: the progress bar's title, e.g. "memory study".
        presets: its `Presets`.
        plan: `(params, prefix) -> specs` (see the module's docstring).
        analyse: `(db, specs, params, out) -> result`.
        files: `result -> {file name: text}`, written into the output folder together; the
            first is the one the last console line names.
        lines: `(result, out, console)`: print the study's tables and answer (default:
            nothing); `out` is the output folder.
        label: `spec -> str`, its line on the progress bar (default: its `label`).
        prefix: the experiments' prefix when it is not `name`.
        record: `(result, ran)`: what the run adds to the result before the files are
            written (default: `seconds_running` and `workers`).
        with_runs: `(params, runs) -> params` for `--runs` (default: its `runs` field).
        configure: `(params, args) -> params`: the study's own options (default: none).
        extra: `(args, params, db, workers) -> dict`: a step after the batch (e.g. a peer's
            runs), its record handed to `record` in `Ran.extra`.
        one_thread_quick: run `--quick` with one worker on one Numba thread (small
            populations fill one kernel chunk: threads only add synchronisation).
        say_seconds: end the last console line with the seconds of runs.
        min_runs: the fewest runs `--runs` takes (default 2).
        max_segment: generations per stored segment at most (None: a whole run; see
            `evorobo.runs.batch.run_experiments`).
    """

    name: str
    title: str
    presets: Presets
    plan: Callable[[Any, str], list[dict]]
    analyse: Callable[[Path, list[dict], Any, Path], dict]
    files: Callable[[dict], dict[str, str]]
    lines: Callable[[dict, Path, Any], None] = _no_lines
    label: Callable[[dict], str] | None = None
    prefix: str | None = None
    record: Callable[[dict, Ran], None] = _record
    with_runs: Callable[[Any, int], Any] = _with_runs
    configure: Callable[[Any, argparse.Namespace], Any] | None = None
    extra: Callable[[argparse.Namespace, Any, Path, int], dict] | None = None
    one_thread_quick: bool = False
    say_seconds: bool = True
    min_runs: int = 2
    max_segment: int | None = None

    def experiment_prefix(self, quick: bool) -> str:
        """`memory` or `memory-quick`: what every experiment name of the preset starts with."""
        base = self.prefix or self.name
        return f"{base}-quick" if quick else base

    def default_out(self, db: Path, quick: bool) -> Path:
        """The output folder when `--out` is not given: next to the database."""
        return Path(db).parent / (f"{self.name}-quick" if quick else self.name)


# -- options --------------------------------------------------------------------------------------


def add_options(p: argparse.ArgumentParser, study: Recipe, quick: str, runs: str,
                seed: int | None = None,
                before: dict[str, Callable[[argparse.ArgumentParser], None]] | None = None,
                helps: dict[str, str] | None = None) -> None:
    """The options every study takes, in this order: `--quick`, `--db`, `--workers`, `--runs`,
    `--out`, `--analyse-only`, `--quiet`, `--set`, `--seed`.

    Args:
        quick, runs: the help texts of `--quick` and `--runs`.
        seed: the seed the presets use (default: the full preset's `seed`).
        before: the study's own options, added before the shared option named (e.g.
            `{"--db": add_cases}`), so that its `--help` reads in the order it always has.
        helps: help texts of `--out` and `--analyse-only` other than the driver's.
    """
    before = before or {}
    helps = helps or {}

    def own(flag: str) -> None:
        if flag in before:
            before[flag](p)

    p.add_argument("--quick", action="store_true", help=quick)
    own("--db")
    options.add_db(p)
    own("--workers")
    options.add_workers(p)
    own("--runs")
    p.add_argument("--runs", type=int, default=None, help=runs)
    own("--out")
    p.add_argument("--out", type=Path, default=None,
                   help=helps.get("--out", "folder for tables and figures (default: next to "
                                           "the database)"))
    own("--analyse-only")
    p.add_argument("--analyse-only", action="store_true",
                   help=helps.get("--analyse-only",
                                  "do not run anything: analyse what the database holds"))
    options.add_quiet(p)
    options.add_set(p)
    seed = study.presets.full.seed if seed is None else seed
    options.add_seed(p, None, f"the preset's, {seed}; another seed names the experiments "
                              "after it")


def preset(study: Recipe, args: argparse.Namespace):
    """The parameters `args` ask for: the quick or full preset, with `--runs` (at least
    `Recipe.min_runs`) and the study's own options (`Recipe.configure`)."""
    from evorobo.errors import UserError

    params = study.presets.quick if args.quick else study.presets.full
    if args.runs is not None:
        if args.runs < study.min_runs:
            raise UserError(f"--runs: must be at least {study.min_runs}, got {args.runs}")
        params = study.with_runs(params, args.runs)
    if study.configure is not None:
        params = study.configure(params, args)
    return params


def overridden(specs: list[dict], args: argparse.Namespace) -> list[dict]:
    """`--set` (and `--seed`) applied to every experiment; they are named after the overrides."""
    sets = list(getattr(args, "set", None) or [])
    seed = getattr(args, "seed", None)
    if seed is not None:
        sets.append(f"experiment.seed={seed}")
    return options.study_overrides(specs, sets)


# -- running and writing ------------------------------------------------------------------------


def run_plan(specs: list[dict], db: Path, workers: int, quiet: bool = False,
             title: str | None = "study", label: Callable[[dict], str] | None = None,
             max_segment: int | None = None) -> None:
    """Run (or resume) every experiment of `specs` through the batch runner; `label(spec)`
    names each on the progress bar (default its `label`) after `title` (None: no line
    before each experiment's progress); `max_segment`: generations per stored segment at
    most (None: a whole run)."""
    from evorobo.runs.batch import run_experiments

    name = label or (lambda s: s["label"])
    run_experiments([(name(s), s["config"]) for s in specs], db, workers=workers, quiet=quiet,
                    title=title, max_segment=max_segment)


def analysed(analyse: Callable[[], dict], db: Path) -> dict:
    """`analyse()`, with a damaged or unreadable database as a one-line error."""
    import sqlite3

    from pandas.errors import DatabaseError as PandasDatabaseError

    from evorobo.errors import UserError

    try:
        return analyse()
    except (sqlite3.DatabaseError, PandasDatabaseError) as exc:
        raise UserError(f"{db}: damaged or unreadable database "
                        f"({exc.__cause__ or exc})") from None


def write_files(out: Path, texts: dict[str, str], db: Path | None = None) -> None:
    """`{file name: text}` into `out`, all or none (`evorobo.files.write_texts`); the database
    `db` is an input no output may overwrite."""
    from evorobo.files import ensure_dir, write_texts

    ensure_dir(out)
    write_texts({out / n: t for n, t in texts.items()}, inputs=[db] if db is not None else [])


@contextlib.contextmanager
def _one_thread(on: bool):
    if not on:
        yield
        return
    import numba

    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:  # leave the caller's setting as it was (tests share a process)
        numba.set_num_threads(threads)


def drive(study: Recipe, args: argparse.Namespace) -> int:
    """The whole `evorobo study NAME` command (see the module's docstring); the exit status."""
    params = preset(study, args)
    workers = options.check_workers(args.workers)
    options.check_seed(getattr(args, "seed", None))
    one = study.one_thread_quick and args.quick and workers == 1 and not args.analyse_only
    with _one_thread(one):
        return _drive(study, args, params, workers)


def _drive(study: Recipe, args: argparse.Namespace, params, workers: int) -> int:
    db = Path(args.db)
    out = args.out or study.default_out(db, args.quick)
    specs = overridden(study.plan(params, study.experiment_prefix(args.quick)), args)
    extra: dict = {}
    t0 = time.perf_counter()
    if not args.analyse_only:
        run_plan(specs, db, workers, quiet=args.quiet, title=study.title, label=study.label,
                 max_segment=study.max_segment)
    seconds = None if args.analyse_only else time.perf_counter() - t0
    if not args.analyse_only and study.extra is not None:
        extra = study.extra(args, params, db, workers)
    result = analysed(lambda: study.analyse(db, specs, params, out), db)
    ran = Ran(seconds, workers, extra, out)
    study.record(result, ran)
    texts = study.files(result)
    write_files(out, texts, db)
    con = options.results_console()  # a log file: lines are not wrapped, tables fit 80 columns
    study.lines(result, out, con)
    tail = "" if seconds is None or not study.say_seconds else f"; {seconds:.0f} s of runs"
    con.print(f"tables, figures and {next(iter(texts))} in {out}{tail}", markup=False,
              highlight=False)
    return 0


# -- the report page ------------------------------------------------------------------------------


def preset_result(study: Recipe, db: Path, out: Path, quick: bool) -> dict:
    """The analysis of one preset as it stands in the database (its figures into `out`)."""
    params = study.presets.quick if quick else study.presets.full
    specs = study.plan(params, study.experiment_prefix(quick))
    return study.analyse(Path(db), specs, params, Path(out))


@dataclass(frozen=True)
class Found:
    """One thing a report page found to analyse (`study_page`): a preset, a group of settings
    or one experiment.

    Args:
        label: names it in the page (titles, captions, errors), e.g. "quick preset".
        names: its experiments (the rows of the generic table when its analysis fails).
        analyse: `(folder, errors) -> result`, its analysis (figures into the temporary
            `folder`); a part that fails without failing it adds a line to `errors`.
        prefix: what its figures' file names in the report start with; a callable gets the
            number of figures the page holds so far.
    """

    label: str
    names: list[str]
    analyse: Callable[[Path, list[str]], dict]
    prefix: str | Callable[[int], str]


def failed(found: Found, exc: Exception, data: dict, what: str = "Per experiment") -> dict:
    """What a page shows for `found` when its analysis raised `exc`: the error named, and the
    generic table of its experiments (`evorobo.report.blocks.generic_table`), titled
    `what (label)`."""
    from evorobo.report.blocks import generic_table

    return {"errors": [f"{found.label}: {exc}"],
            "tables": [generic_table(found.names, data, f"{what} ({found.label})")]}


def study_page(found: list[Found], content: Callable[[dict, str], dict], names: list[str],
               data: dict, figdir: Path, *,
               figures: Callable[[dict, str, Path], tuple[list, dict]] | None = None,
               fallback: Callable[[Found, Exception, dict], dict] = failed,
               table: Callable[[list], dict | None] | None = None,
               replays: Callable[[list[str], dict], list] | None = None,
               more: Callable[[list[str], dict, Path], dict] | None = None) -> dict:
    """The frame of a study's report page (`evorobo.studies.protocol.PageContent`): each of
    `found` in turn analysed in a temporary folder, `figures(result, label, folder) ->
    (files, {file name: caption})` (default: the result's `figures`, no captions) copied into
    `figdir`, then `content(result, label)` (its tables, findings, ...) added to the page; an
    analysis that raises gets `fallback(found, exc, data)` instead (default `failed`). The
    `rows` of a content or fallback are the rows of the page's one table across what was found,
    `table(rows)`, put first (None: no table). Then `replays(names, data)` (the best runs
    replayed) and `more(names, data, figdir)` (the page's own blocks, e.g. a stored summary)
    are added."""
    import tempfile

    from evorobo.report.blocks import copy_figures

    sec: dict = {"tables": [], "errors": [], "findings": [], "figures": [], "replays": []}
    rows: list = []

    def add(part: dict) -> None:
        for key, value in part.items():
            (rows if key == "rows" else sec.setdefault(key, [])).extend(value)

    for f in found:
        with tempfile.TemporaryDirectory() as tmp:
            try:
                res = f.analyse(Path(tmp), sec["errors"])
            except Exception as exc:
                add(fallback(f, exc, data))
                continue
            files, captions = (figures(res, f.label, Path(tmp)) if figures is not None
                               else (res.get("figures", []), {}))
            prefix = f.prefix(len(sec["figures"])) if callable(f.prefix) else f.prefix
            sec["figures"] += copy_figures(files, figdir, prefix, captions)
        add(content(res, f.label))
    if table is not None:
        t = table(rows)
        if t is not None:
            sec["tables"].insert(0, t)
    if replays is not None:
        sec["replays"] += replays(names, data)
    if more is not None:
        add(more(names, data, figdir))
    return sec


def report_page(study: Recipe, content: Callable[[dict, str], dict], db: Path,
                names: list[str], data: dict, figdir: Path, *,
                result: Callable[[Path, Path, bool], dict] | None = None,
                captions: Callable[[dict, str], dict] | None = None,
                replays: Callable[[list[str], dict], list] | None = None) -> dict:
    """A study's report page (`evorobo.studies.protocol.Study.report_page`) on `study_page`,
    one `Found` per preset whose experiments are in `names`: the preset's analysis,
    `result(db, folder, quick)` (default `preset_result`), its figures with captions from
    `captions(result, label)`, `content(result, label)` merged in; an analysis that fails is
    named in the page's errors, with the experiments' generic table instead.
    `replays(names, data)` adds the page's replays."""
    analyse = result or (lambda db, out, quick: preset_result(study, db, out, quick))
    found = []
    for quick in (True, False):
        prefix = study.experiment_prefix(quick) + "-"
        mine = [n for n in names if n.startswith(prefix) and (quick or "-quick-" not in n)]
        if mine:
            found.append(Found("quick preset" if quick else "full preset", mine,
                               lambda folder, errors, quick=quick: analyse(db, folder, quick),
                               study.experiment_prefix(quick)))

    def figures(res: dict, label: str, folder: Path) -> tuple[list, dict]:
        return res.get("figures", []), captions(res, label) if captions else {}

    return study_page(found, content, names, data, figdir, figures=figures, replays=replays)
