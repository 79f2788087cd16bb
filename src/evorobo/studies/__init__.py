"""The studies floor: the study base class (`protocol.Study`), finding one by slug
(`registry.load_study`: an entry point of the group `evorobo.studies`), the study driver a
study may be built on (`driver`), `evorobo study`/`evorobo reproduce` (`cli`, `reproduce`) and
the report with the studies' pages (`build_report`). The studies themselves (memory, symmetry,
modular, jefferson, baseline) are the book, the package `evorobo_studies` beside this one,
registered through the same entry points as any other package's: nothing here imports it."""
from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "Study": "evorobo.studies.protocol",
    "check_study": "evorobo.studies.protocol",
    "studies": "evorobo.studies.registry",
    "load_study": "evorobo.studies.registry",
    "study_of": "evorobo.studies.registry",
    "report_pages": "evorobo.studies.registry",
    "build_report": "evorobo.studies.report_site",
    "driver": "evorobo.studies.driver",
}
__all__ = list(_NAMES)
__getattr__, __dir__ = lazy(__name__, _NAMES)
