"""The study protocol: what a module must provide to be an evorobo study.

A study is an experiment plan with its analysis: `evorobo study SLUG` runs it, `evorobo
reproduce` runs every study that takes part, `evorobo report` gives it a page, `evorobo bench
scaling SLUG` times it. A package adds one through the `evorobo.studies` entry-point group
(`[project.entry-points."evorobo.studies"] mystudy = "mypkg.mystudy"`), as the book that comes
with evorobo (the package `evorobo_studies`: memory, symmetry, modular, jefferson, baseline)
does in evorobo's own pyproject.toml.

A study module keeps its top level light (argparse and constants; numpy, the runner and the
kernels are imported inside its functions): the CLI imports every study to list it.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

__all__ = ["Study", "REQUIRED", "OPTIONAL", "check_study", "PageContent"]

REQUIRED = ("HELP", "add_arguments", "run")
OPTIONAL = ("TITLE", "SUMMARY", "COMMAND", "PREFIXES", "REPRODUCE", "ORDER", "report_page",
            "scaling_base", "add_commands")

PageContent = dict[str, Any]
"""What `report_page` returns, all keys optional: `tables` (a list of `{"title", "headers",
"rows", "note"}`, rows of strings), `findings` (sentences), `figures` (`{"file", "caption"}`,
files already copied into the report's figure folder; `file` None for a figure left out, the
caption saying why), `replays` (what a task's `replay` returned, with a `title`), `errors`
(sentences for the report's notes)."""


@runtime_checkable
class Study(Protocol):
    """Required: `HELP`, `add_arguments`, `run`. The rest is optional (looked up with `getattr`)."""

    HELP: str
    """One line for `evorobo study --help` and the study's own `--help`."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """The study's options. To take part in `evorobo reproduce` it must accept `--db`,
        `--workers` and `--quick` (and may accept `--quiet`): `evorobo.options` has them."""

    def run(self, args: argparse.Namespace) -> int:
        """Run (resuming what the database holds) and analyse; the exit status."""
        ...


class _Optional(Protocol):
    """The optional members of a study, documented (not checked by `isinstance`)."""

    TITLE: str
    """The heading of its report page (a study without `report_page` gets no page)."""

    SUMMARY: str
    """A paragraph for its report page and the report's index: what the study asks."""

    COMMAND: str
    """The command a reader runs to fill its page (e.g. `evorobo study memory --quick`)."""

    PREFIXES: tuple[str, ...]
    """Experiment names that belong to it start with one of these (the report groups by them)."""

    REPRODUCE: bool
    """Whether `evorobo reproduce` runs it (default False)."""

    ORDER: int
    """Its place among the studies (the report's pages, `evorobo reproduce`, `evorobo study
    --help`): by ORDER, then by slug (default `registry.DEFAULT_ORDER`, after the book's)."""

    def add_commands(self, hooks: Any) -> None:
        """Commands of its own beyond `evorobo study SLUG`, added through the hooks the engine
        opens (`evorobo.cli_hooks.CommandHooks`: `hooks.subcommands("pursuit")`,
        `hooks.bench`); called once per `evorobo` command line, after every study's `study`
        subcommand and `reproduce` are registered."""

    def report_page(self, db: Path, names: list[str], data: dict, figdir: Path) -> PageContent:
        """Its report page's contents for the experiments `names` of the database `db`;
        `data` holds the store's tables as pandas frames (`experiments`, `runs`, `generations`,
        `elites`, `provenance`), `figdir` is where its figures go. It may raise: the report
        then shows per-experiment statistics (`evorobo.report.blocks.generic_table`) and the
        error."""

    def scaling_base(self) -> dict:
        """A small experiment for `evorobo bench scaling SLUG`: `{"config": raw config dict,
        "set": {"section.key": value, ...} applied to it, "vary": "KEY=V1,V2,..." (the
        default parameter to vary)}`."""


def check_study(obj, slug: str) -> None:
    """Raise TypeError unless `obj` provides the required members with the right shapes."""
    missing = [n for n in REQUIRED if not hasattr(obj, n)]
    if missing:
        raise TypeError(f"study {slug!r}: {_name(obj)} is not a study (missing "
                        f"{', '.join(missing)}; see evorobo.studies.protocol)")
    if not isinstance(obj.HELP, str):
        raise TypeError(f"study {slug!r}: HELP must be a string")
    if hasattr(obj, "report_section") and not hasattr(obj, "report_page"):
        # the member's name before 2026-12-17: said, not silently ignored (no page)
        raise TypeError(f"study {slug!r}: report_section is now called report_page")
    for name in ("add_arguments", "run", "report_page", "scaling_base", "add_commands"):
        f = getattr(obj, name, None)
        if (f is not None or name in REQUIRED) and not callable(f):
            raise TypeError(f"study {slug!r}: {name} is not callable")
    for name in ("TITLE", "SUMMARY", "COMMAND"):
        v = getattr(obj, name, None)
        if v is not None and not isinstance(v, str):
            raise TypeError(f"study {slug!r}: {name} must be a string")
    order = getattr(obj, "ORDER", 0)
    if isinstance(order, bool) or not isinstance(order, int):
        raise TypeError(f"study {slug!r}: ORDER must be an integer")
    p = getattr(obj, "PREFIXES", ())
    if not (isinstance(p, tuple) and all(isinstance(x, str) and x for x in p)):
        raise TypeError(f"study {slug!r}: PREFIXES must be a tuple of non-empty strings")
    if getattr(obj, "report_page", None) is not None and getattr(obj, "TITLE", None) is None:
        raise TypeError(f"study {slug!r}: a study with report_page needs a TITLE")


def _name(obj) -> str:
    return repr(getattr(obj, "__name__", None) or type(obj).__name__)
