"""The study protocol: the `Study` base class, what an evorobo study is, and the module form a
study may take instead (a module with the same members, read into a `Study`).

A study is an experiment plan with its analysis: `evorobo study SLUG` runs it, `evorobo
reproduce` runs every study that takes part, `evorobo report` gives it a page, `evorobo bench
scaling SLUG` times it. A package adds one through the `evorobo.studies` entry-point group
(`[project.entry-points."evorobo.studies"] mystudy = "mypkg.mystudy:STUDY"`, a `Study`
instance, or `"mypkg.mystudy"`, a module in the module form), as the book that comes with
evorobo (the package `evorobo_studies`: memory, symmetry, modular, jefferson, baseline, each a
`Study` subclass's instance, `evorobo_studies.SLUG.study:STUDY`) does in evorobo's own
pyproject.toml.

The module form: required `HELP` (the `help`), `add_arguments(parser)`, `run(args) -> int`;
optional `TITLE`, `SUMMARY`, `COMMAND`, `PREFIXES`, `REPRODUCE`, `ORDER` (the attributes of the
same names in lower case) and `report_page`, `scaling_base`, `add_commands` (the methods).

A study module keeps its top level light (argparse and constants; numpy, the runner and the
kernels are imported inside its functions): the CLI imports every study to list it.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

__all__ = ["Study", "REQUIRED", "OPTIONAL", "DEFAULT_ORDER", "check_study", "PageContent"]

REQUIRED = ("HELP", "add_arguments", "run")
OPTIONAL = ("TITLE", "SUMMARY", "COMMAND", "PREFIXES", "REPRODUCE", "ORDER", "report_page",
            "scaling_base", "add_commands")

PageContent = dict[str, Any]
"""What `report_page` returns, all keys optional: `tables` (a list of `{"title", "headers",
"rows", "note"}`, rows of strings), `findings` (sentences), `figures` (`{"file", "caption"}`,
files already copied into the report's figure folder; `file` None for a figure left out, the
caption saying why), `replays` (what a task's `replay` returned, with a `title`), `errors`
(sentences for the report's notes)."""


DEFAULT_ORDER = 1000  # a study without an order comes after those with one (then by slug)


class Study:
    """A study: what the CLI, `evorobo reproduce`, the report and `bench scaling` know of one,
    and the one thing the registry gives them (`evorobo.studies.registry.studies`).

    Write one as a subclass (its `help`, `add_arguments` and `run`; the rest optional) and name
    an instance in the `evorobo.studies` entry-point group (`"mypkg.mystudy:STUDY"`), or as a
    module with the same members in the module form (`HELP`, `TITLE`, `SUMMARY`, `COMMAND`,
    `PREFIXES`, `REPRODUCE`, `ORDER` and the functions `add_arguments`, `run`, `report_page`,
    `scaling_base`, `add_commands`; see the module's docstring), which the registry reads into
    a `Study` (`Study.from_module`). The book's studies are subclasses
    (`evorobo_studies.SLUG.study.STUDY`)."""

    slug: str
    """Its name: `evorobo study SLUG`, `study-SLUG.html` (the entry point's name)."""
    help: str
    """One line for `evorobo study --help` and the study's own `--help`."""
    title: str
    """The heading of its report page (default: the slug; a study without `report_page` gets
    no page)."""
    summary: str
    """A paragraph for its report page and the report's index (default: `help`)."""
    command: str
    """The command a reader runs to fill its page (default `evorobo study SLUG`)."""
    prefixes: tuple[str, ...] = ()
    """Experiment names that belong to it start with one of these (the report groups by them)."""
    reproduce: bool = False
    """Whether `evorobo reproduce` runs it."""
    order: int = DEFAULT_ORDER
    """Its place among the studies (the report's pages, `evorobo reproduce`, `evorobo study
    --help`): by order, then by slug."""

    def __init__(self, slug: str, help: str, *, title: str | None = None,
                 summary: str | None = None, command: str | None = None,
                 prefixes: tuple[str, ...] = (), reproduce: bool = False,
                 order: int = DEFAULT_ORDER):
        self.slug, self.help = slug, help
        self.title = title or slug
        self.summary = summary or help
        self.command = command or f"evorobo study {slug}"
        self.prefixes, self.reproduce, self.order = tuple(prefixes), bool(reproduce), order

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.slug!r})"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """The study's options. To take part in `evorobo reproduce` it must accept `--db`,
        `--workers` and `--quick` (and may accept `--quiet`): `evorobo.options` has them."""
        raise NotImplementedError

    def run(self, args: argparse.Namespace) -> int:
        """Run (resuming what the database holds) and analyse; the exit status."""
        raise NotImplementedError

    def report_page(self, db: Path, names: list[str], data: dict, figdir: Path) -> PageContent:
        """Its report page's contents for the experiments `names` of the database `db`;
        `data` holds the store's tables as pandas frames (`experiments`, `runs`, `generations`,
        `elites`, `provenance`), `figdir` is where its figures go. It may raise: the report
        then shows per-experiment statistics (`evorobo.report.blocks.generic_table`) and the
        error. A study that does not define it has no page."""
        raise NotImplementedError

    def scaling_base(self) -> dict:
        """A small experiment for `evorobo bench scaling SLUG`: `{"config": raw config dict,
        "set": {"section.key": value, ...} applied to it, "vary": "KEY=V1,V2,..." (the
        default parameter to vary)}`. A study that does not define it is not offered there."""
        raise NotImplementedError

    def add_commands(self, hooks: Any) -> None:
        """Commands of its own beyond `evorobo study SLUG`, added through the hooks the engine
        opens (an `evorobo.cli_hooks.CommandHooks`: `hooks.subcommands("pursuit")`,
        `hooks.bench`); called once per `evorobo` command line, after every study's `study`
        subcommand and `reproduce` are registered. Default: none."""

    @property
    def has_page(self) -> bool:
        return type(self).report_page is not Study.report_page

    @property
    def has_scaling(self) -> bool:
        return type(self).scaling_base is not Study.scaling_base

    def owns(self, experiment: str) -> bool:
        """Whether the experiment belongs to it (its name starts with one of `prefixes`)."""
        return any(str(experiment).startswith(p) for p in self.prefixes)

    @staticmethod
    def from_module(module: Any, slug: str) -> Study:
        """The study a module in the module form defines (checked: `check_study`)."""
        check_study(module, slug)
        return _ModuleStudy(module, slug)


class _ModuleStudy(Study):
    """A study in the module form, read into a `Study`: its members are the module's."""

    def __init__(self, module: Any, slug: str):
        super().__init__(slug, module.HELP, title=getattr(module, "TITLE", None),
                         summary=getattr(module, "SUMMARY", None),
                         command=getattr(module, "COMMAND", None),
                         prefixes=getattr(module, "PREFIXES", ()),
                         reproduce=getattr(module, "REPRODUCE", False),
                         order=getattr(module, "ORDER", DEFAULT_ORDER))
        self.module = module

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        self.module.add_arguments(parser)

    def run(self, args: argparse.Namespace) -> int:
        return self.module.run(args)

    def report_page(self, db: Path, names: list[str], data: dict, figdir: Path) -> PageContent:
        return self.module.report_page(db, names, data, figdir)

    def scaling_base(self) -> dict:
        return self.module.scaling_base()

    def add_commands(self, hooks: Any) -> None:
        add = getattr(self.module, "add_commands", None)
        if add is not None:
            add(hooks)

    @property
    def has_page(self) -> bool:
        return getattr(self.module, "report_page", None) is not None

    @property
    def has_scaling(self) -> bool:
        return getattr(self.module, "scaling_base", None) is not None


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
