"""The studies evorobo knows: those a package registers in the `evorobo.studies` entry-point
group, the book's own (`evorobo_studies`, this distribution's pyproject.toml) as any other
package's. See `evorobo.studies.protocol`.

Everything above the studies (the CLI, `evorobo reproduce`, the report, `bench scaling`) finds a
study here, by slug, and knows nothing else of it; no engine module imports the book.

Where the entry points come from: the installed distributions' metadata
(`importlib.metadata.entry_points`), and, when evorobo runs from a source tree (its package
folder under `src/` beside a `pyproject.toml` of the project `evorobo`), that pyproject's
`[project.entry-points."evorobo.studies"]` table too: the one place the book's studies are
listed, read whether or not this checkout is the one installed (`PYTHONPATH=src` beside
another install). Where both name a study, the source tree's wins.
"""

from __future__ import annotations

from evorobo.errors import UserError
from evorobo.studies.protocol import DEFAULT_ORDER, Study

__all__ = ["ENTRY_POINT_GROUP", "DEFAULT_ORDER", "studies", "slugs", "load_study", "study_of",
           "report_pages", "source_tree_entry_points"]

ENTRY_POINT_GROUP = "evorobo.studies"


def source_tree_entry_points() -> dict:
    """The `evorobo.studies` entry points of the source tree evorobo runs from (its
    pyproject.toml), or {} when it runs from an installed copy."""
    import tomllib
    from importlib.metadata import EntryPoint
    from pathlib import Path

    import evorobo

    pyproject = Path(evorobo.__file__).resolve().parents[2] / "pyproject.toml"
    if Path(evorobo.__file__).resolve().parents[1].name != "src" or not pyproject.is_file():
        return {}
    try:
        project = tomllib.loads(pyproject.read_text()).get("project", {})
    except (OSError, ValueError):
        return {}
    if project.get("name") != "evorobo":
        return {}
    table = project.get("entry-points", {}).get(ENTRY_POINT_GROUP, {})
    return {name: EntryPoint(name, value, ENTRY_POINT_GROUP) for name, value in table.items()}


def _entry_points() -> dict:
    from importlib.metadata import entry_points

    found = {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}
    return {**found, **source_tree_entry_points()}


def studies(broken: list | None = None) -> tuple[Study, ...]:
    """Every study of the entry points, by `order` (the book's: memory, symmetry, modular,
    jefferson, baseline; a study without one after them), then by slug. A study that fails to
    load raises, unless `broken` is a list: then it is skipped and `(slug, reason)` appended
    (the report names it in its notes and shows the rest)."""
    out = []
    eps = _entry_points()
    for slug in sorted(eps):
        try:
            out.append(_load(slug, eps))
        except Exception as exc:
            if broken is None:
                raise
            broken.append((slug, str(exc) if isinstance(exc, UserError)
                           else f"{type(exc).__name__}: {exc}"))
    return tuple(sorted(out, key=lambda s: (s.order, s.slug)))


def slugs() -> list[str]:
    """The slugs of every study found."""
    return [s.slug for s in studies()]


def load_study(slug: str) -> Study:
    """The study `slug` (an `evorobo.studies` entry point); an unknown one is a one-line
    `UserError` listing the known."""
    return _load(slug, _entry_points())


def _load(slug: str, eps: dict) -> Study:
    if slug not in eps:
        raise UserError(f"unknown study {slug!r} (choose {', '.join(sorted(eps))})")
    try:
        module = eps[slug].load()
    except Exception as exc:
        raise UserError(f"study {slug!r}: entry point {eps[slug].value} failed to load: "
                        f"{type(exc).__name__}: {exc}") from None
    if isinstance(module, Study):
        if module.slug != slug:
            raise TypeError(f"study {slug!r}: entry point {eps[slug].value} names the study "
                            f"{module.slug!r}")
        return module
    return Study.from_module(module, slug)


def study_of(experiment: str) -> Study | None:
    """The study an experiment name belongs to (the first whose prefix matches), or None."""
    return next((s for s in studies() if s.owns(experiment)), None)


def report_pages(skipped: list[str] | None = None) -> list[Study]:
    """The studies with a report page (`report_page`), in `studies()` order: the `pages` of
    `evorobo.report.site.build`. A study that cannot be loaded is left out and named in
    `skipped` (when given), as the report's notes say it."""
    broken: list = []
    found = [s for s in studies(broken) if s.has_page]
    if skipped is not None:
        skipped.extend(f"study {slug} could not be loaded ({why})" for slug, why in broken)
    return found
