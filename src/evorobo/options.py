"""The options every command shares, defined once so that their names, defaults and help agree.

- `--db PATH`: the results database, `results/evorobo.db` unless the `EVOROBO_DB` environment
  variable names another. Every command that reads or writes results uses it, so a study finds
  what `evorobo reproduce` ran (experiment names carry the study and its preset, e.g.
  `memory-quick-santafe-fsm03`, so quick and full runs never collide in one file).
- `--workers N`: parallel worker processes, 1 by default everywhere (results never depend on N).
- `--quiet`: no progress bars or status lines; errors are still printed.
- `--json`: the result as JSON on stdout (progress and status always go to stderr). Numbers
  that JSON cannot hold (a fitness of +-inf, NaN) are written as null (`dumps`), as in
  `export --format json` and the studies' summary files: the output is always strict JSON.
- `--set SECTION.KEY=VALUE`: override a config key (repeatable); a study applies it to every
  experiment it runs, and names those experiments after the overrides.
- `--seed N`: the seed of a command's randomness (each command documents its default).
- `--eval-workers N`: processes that share each generation's evaluation (`run` and the studies
  that run experiments; the config key `experiment.eval_workers`); results never depend on N.

Output: results go to stdout, progress and status to stderr (`status_console()`); neither
console turns `:name:` codes into emoji (user strings are printed as written); a console on
stdout that is not a terminal never hard-wraps lines (`results_console()`), and `fit_table`
makes a Rich table fit 80 columns (or the terminal) by dropping columns, saying which.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import argparse
    from typing import TypeVar

    from rich.console import Console
    from rich.table import Table

    _T = TypeVar("_T")

DB_ENV = "EVOROBO_DB"
STANDARD_DB = Path("results") / "evorobo.db"
WORKERS = 1
TABLE_WIDTH = 80  # columns a table fits when stdout is not a terminal

HELP = {
    "db": f"results database (default: ${DB_ENV}, else {STANDARD_DB})",
    "workers": f"parallel worker processes (default {WORKERS}; results do not depend on it)",
    "quiet": "no progress bars or status lines (errors are still printed)",
    "json": "print the result as JSON on stdout",
    "set": "override a config key, e.g. evolution.population=50 (repeatable; a study applies "
           "it to each experiment it runs)",
    "seed": "random seed",
    "eval_workers": "processes that share each generation's evaluation (default: the config's "
                    "experiment.eval_workers, else 1; with --executor dask, tasks of the "
                    "cluster; results do not depend on it)",
}


def finite(obj: Any) -> Any:
    """`obj` with every non-finite float (inf, -inf, NaN; numpy's too) replaced by None."""
    import math

    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [finite(v) for v in obj]
    if isinstance(obj, float) or type(obj).__name__.startswith("float"):
        try:
            x = float(obj)
        except (TypeError, ValueError):
            return obj
        return x if math.isfinite(x) else None
    return obj


def dumps(obj: Any, **kw: Any) -> str:
    """Strict JSON text: non-finite numbers become null (never `Infinity`, which is not JSON).
    `default=float` turns numpy numbers into Python ones."""
    import json

    kw.setdefault("default", _plain)
    return json.dumps(finite(obj), allow_nan=False, **kw)


def _plain(v):
    if hasattr(v, "item"):  # a numpy scalar
        return finite(v.item())
    if hasattr(v, "tolist"):  # a numpy array
        return finite(v.tolist())
    raise TypeError(f"{type(v).__name__} is not JSON-able")


def default_db() -> Path:
    """The database a command uses without --db: $EVOROBO_DB, else results/evorobo.db."""
    env = os.environ.get(DB_ENV, "").strip()
    return Path(env) if env else STANDARD_DB


def add_db(p: argparse.ArgumentParser) -> None:
    """Add the shared --db option."""
    p.add_argument("--db", type=Path, default=default_db(), metavar="PATH", help=HELP["db"])


def add_workers(p: argparse.ArgumentParser) -> None:
    """Add the shared --workers option."""
    p.add_argument("--workers", type=int, default=WORKERS, metavar="N", help=HELP["workers"])


def add_eval_workers(p: argparse.ArgumentParser) -> None:
    """Add the shared --eval-workers option."""
    p.add_argument("--eval-workers", type=int, default=None, metavar="N",
                   help=HELP["eval_workers"])


def check_eval_workers(n: int | None) -> int | None:
    """`n` if it is a valid --eval-workers (None: not given), else a one-line `UserError`."""
    from evorobo.errors import UserError

    if n is not None and n < 1:
        raise UserError(f"--eval-workers: must be at least 1, got {n}")
    return n


def add_quiet(p: argparse.ArgumentParser) -> None:
    """Add the shared --quiet option."""
    p.add_argument("--quiet", action="store_true", help=HELP["quiet"])


def add_json(p: argparse.ArgumentParser, what: str | None = None) -> None:
    """Add the shared --json option (`what`: what the JSON holds, for the help)."""
    p.add_argument("--json", action="store_true",
                   help=HELP["json"] + (f" ({what})" if what else ""))


def add_set(p: argparse.ArgumentParser) -> None:
    """Add the shared --set SECTION.KEY=VALUE option (repeatable)."""
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help=HELP["set"])


def add_seed(p: argparse.ArgumentParser, default: int | None, what: str) -> None:
    """`what` says what the default is, e.g. "the preset's, 2006"."""
    p.add_argument("--seed", type=int, default=default, metavar="N",
                   help=f"{HELP['seed']} (default: {what})")


def check_workers(n: int) -> int:
    """`n` if it is a valid --workers, else a one-line `UserError`."""
    from evorobo.errors import UserError

    if n < 1:
        raise UserError(f"--workers: must be at least 1, got {n}")
    return n


def check_seed(n: int | None) -> int | None:
    """`n` if it is a valid --seed (None: not given), else a one-line `UserError`."""
    from evorobo.errors import UserError

    if n is not None and not 0 <= n < 2**63:
        raise UserError(f"--seed: must be in 0..{2**63 - 1}, got {n}")
    return n


# -- a command's options declared once, with `config.param` ---------------------------------------


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def add_params(p: argparse.ArgumentParser, cls: type,
               names: tuple[str, ...] | None = None) -> None:
    """Add to the parser `p` an option `--some-name` for each field `some_name` of the
    dataclass `cls` (or those in `names`, in their order), with the field's type, default and
    `param(...)` help; `checked(cls, args)` then checks the parsed values against the fields'
    ranges and choices. A `bool` field is a flag; a field without a default is required."""
    import dataclasses
    import typing

    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for name in names if names is not None else tuple(fields):
        f, tp = fields[name], hints[name]
        meta = f.metadata or {}
        help_text = meta.get("help") or None
        required = f.default is dataclasses.MISSING
        default = None if required else f.default
        if tp is bool:
            p.add_argument(_flag(name), action="store_true", help=help_text)
            continue
        args = [a for a in typing.get_args(tp) if a is not type(None)] or [tp]
        kind = args[0] if args[0] in (int, float) else None  # a string as argparse reads it
        p.add_argument(_flag(name), type=kind, default=default, required=required,
                       metavar=name.upper(), help=help_text)


def checked(cls: type[_T], args: argparse.Namespace) -> _T:
    """The options of `cls` (a dataclass whose fields declare ranges and choices with
    `config.param`) read from the parsed `args`, each checked (`config.check_value`); an error
    is one line naming the option (`--trials: must be >= 1, found 0`). After construction, a
    `validate()` method (if any) runs the checks that involve several options."""
    import dataclasses
    import typing

    from evorobo.config import check_value

    hints = typing.get_type_hints(cls)
    values = {}
    for f in dataclasses.fields(cls):
        if not f.init or not hasattr(args, f.name):
            continue
        value = getattr(args, f.name)
        values[f.name] = value if value is None and f.default is None else check_value(
            value, hints[f.name], f.metadata, _flag(f.name))
    obj = cls(**values)
    check = getattr(obj, "validate", None)
    if callable(check):
        check()
    return obj


def study_overrides(specs: list[dict], overrides: list[str]) -> list[dict]:
    """A study's experiments with `--set` overrides applied: each spec's config changed and the
    experiment renamed after them (`memory-santafe-gp-evolution.population=100`), so that a
    variant never collides with the preset's experiments in one database."""
    from evorobo.config import apply_overrides

    if not overrides:
        return specs
    # how many processes score a generation is not part of what an experiment is: no new name
    named = [o for o in overrides if o.split("=", 1)[0].strip() != "experiment.eval_workers"]
    tag = "-".join(o.replace(" ", "") for o in named)
    out = []
    for s in specs:
        cfg = apply_overrides(s["config"], overrides)
        if tag:
            cfg["experiment"]["name"] = f"{s['config']['experiment']['name']}-{tag}"
        out.append({**s, "config": cfg, "name": cfg["experiment"]["name"]})
    return out


# -- consoles and tables --------------------------------------------------------------------------


def status_console() -> Console:
    """Progress bars and status lines: stderr, so stdout carries only results (status lines
    are not hard-wrapped when stderr is not a terminal)."""
    from rich.console import Console

    con = Console(stderr=True, emoji=False)
    return con if con.is_terminal else Console(stderr=True, soft_wrap=True, emoji=False)


def results_console() -> Console:
    """Results on stdout; when stdout is not a terminal, lines are never hard-wrapped."""
    from rich.console import Console

    con = Console(emoji=False)  # a name such as ":smile:" is printed as written
    if not con.is_terminal:
        con = Console(width=TABLE_WIDTH, soft_wrap=True, emoji=False)
    return con


def fit_table(table: Table, console: Console, keep: int = 1,
              note: str = "--json has them all") -> Table:
    """Drop the rightmost columns (after the first `keep`) until `table` fits the console's
    width (80 columns when not a terminal), and say in the caption which were dropped."""
    from rich.measure import Measurement

    width = console.width
    dropped = []
    while len(table.columns) > keep + 1:
        need = Measurement.get(console, console.options.update(width=10**4), table).maximum
        if need <= width:
            break
        dropped.append(str(table.columns[-1].header))
        del table.columns[-1]
    if dropped:
        extra = f"columns not shown to fit {width}: {', '.join(reversed(dropped))} ({note})"
        table.caption = f"{table.caption}; {extra}" if table.caption else extra
    return table
