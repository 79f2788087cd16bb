"""The studies evorobo knows: the built-in ones (`evorobo.studies.SLUG`) and those a package
registers in the `evorobo.studies` entry-point group. See `evorobo.studies.protocol`.

Everything above the studies (the CLI, `evorobo reproduce`, the report, `bench scaling`) finds a
study here, by slug, and knows nothing else of it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType

from evorobo.errors import UserError
from evorobo.studies.protocol import check_study

ENTRY_POINT_GROUP = "evorobo.studies"
# The built-in studies, in the order the report and `evorobo reproduce` show them.
BUILTIN = ("memory", "symmetry", "modular", "jefferson", "baseline")


@dataclass(frozen=True)
class StudyEntry:
    """A loaded study: its slug and module, with the optional members filled in."""

    slug: str
    module: ModuleType

    @property
    def help(self) -> str:
        return self.module.HELP

    @property
    def title(self) -> str:
        return getattr(self.module, "TITLE", None) or self.slug

    @property
    def summary(self) -> str:
        return getattr(self.module, "SUMMARY", None) or self.module.HELP

    @property
    def command(self) -> str:
        return getattr(self.module, "COMMAND", None) or f"evorobo study {self.slug}"

    @property
    def prefixes(self) -> tuple[str, ...]:
        return tuple(getattr(self.module, "PREFIXES", ()))

    @property
    def reproduce(self) -> bool:
        return bool(getattr(self.module, "REPRODUCE", False))

    @property
    def has_page(self) -> bool:
        return getattr(self.module, "report_page", None) is not None

    def owns(self, experiment: str) -> bool:
        return any(str(experiment).startswith(p) for p in self.prefixes)


def _entry_points() -> dict:
    from importlib.metadata import entry_points

    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def studies(broken: list | None = None) -> tuple[StudyEntry, ...]:
    """Every study, built-in first (BUILTIN order), then the entry points (by name). A study
    that fails to load raises, unless `broken` is a list: then it is skipped and `(slug,
    reason)` appended (the report names it in its notes and shows the rest)."""
    out = []
    for slug in list(BUILTIN) + sorted(set(_entry_points()) - set(BUILTIN)):
        try:
            out.append(load_study(slug))
        except Exception as exc:
            if broken is None:
                raise
            broken.append((slug, str(exc) if isinstance(exc, UserError)
                           else f"{type(exc).__name__}: {exc}"))
    return tuple(out)


def slugs() -> list[str]:
    """The slugs of every study found."""
    return [s.slug for s in studies()]


def load_study(slug: str) -> StudyEntry:
    """The study `slug` (built-in, else an `evorobo.studies` entry point); an unknown one is a
    one-line `UserError` listing the known."""
    if slug in BUILTIN:
        module = importlib.import_module(f"evorobo.studies.{slug}")
    else:
        eps = _entry_points()
        if slug not in eps:
            known = ", ".join(list(BUILTIN) + sorted(eps))
            raise UserError(f"unknown study {slug!r} (choose {known})")
        try:
            module = eps[slug].load()
        except Exception as exc:
            raise UserError(f"study {slug!r}: entry point {eps[slug].value} failed to load: "
                            f"{type(exc).__name__}: {exc}") from None
    check_study(module, slug)
    return StudyEntry(slug, module)


def study_of(experiment: str) -> StudyEntry | None:
    """The study an experiment name belongs to (the first whose prefix matches), or None."""
    return next((s for s in studies() if s.owns(experiment)), None)


def report_pages(skipped: list[str] | None = None) -> list[StudyEntry]:
    """The studies with a report page (`report_page`), in `studies()` order: the `pages` of
    `evorobo.report.site.build`. A study that cannot be loaded is left out and named in
    `skipped` (when given), as the report's notes say it."""
    broken: list = []
    found = [s for s in studies(broken) if s.has_page]
    if skipped is not None:
        skipped.extend(f"study {slug} could not be loaded ({why})" for slug, why in broken)
    return found
