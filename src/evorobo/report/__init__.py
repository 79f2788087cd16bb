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
__all__ = ["build", "generic_table", "interval_text", "copy_figures", "best_replays"]

# Static tools (mypy, pyright, editors) read TYPE_CHECKING as true and see the names
# imported; at run time each is imported on first use (`evorobo._lazy`), so importing
# the package stays light. (A constant, so that the package does not import typing.)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from evorobo.report.blocks import best_replays, copy_figures, generic_table, interval_text
    from evorobo.report.site import build
else:
    __getattr__, __dir__ = lazy(__name__, _NAMES)
