"""The static HTML report of a results database (`build(db, out, pages=...)`: the study pages
come from the studies floor, `evorobo.build_report` hands them over), and the building blocks of
a study's report page (`evorobo.report.blocks`)."""
from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "build": "evorobo.report.site",
    "generic_table": "evorobo.report.blocks",
    "interval_text": "evorobo.report.blocks",
    "copy_figures": "evorobo.report.blocks",
    "best_replays": "evorobo.report.blocks",
}
__all__ = list(_NAMES)
__getattr__, __dir__ = lazy(__name__, _NAMES)
