"""The studies: the protocol a study follows (`protocol.Study`), finding one by slug
(`registry.load_study`: built-in or entry point `evorobo.studies`), and the built-in studies
(memory, symmetry, modular, jefferson, baseline), each a module or a package (memory and
baseline on the study driver, `driver`); the report with their pages
(`build_report`)."""
from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "Study": "evorobo.studies.protocol",
    "check_study": "evorobo.studies.protocol",
    "studies": "evorobo.studies.registry",
    "load_study": "evorobo.studies.registry",
    "study_of": "evorobo.studies.registry",
    "report_pages": "evorobo.studies.registry",
    "build_report": "evorobo.studies.report_site",
    "memory": "evorobo.studies.memory",
    "symmetry": "evorobo.studies.symmetry",
    "modular": "evorobo.studies.modular",
    "jefferson": "evorobo.studies.jefferson",
    "baseline": "evorobo.studies.baseline",
    "driver": "evorobo.studies.driver",
}
__all__ = list(_NAMES)
__getattr__, __dir__ = lazy(__name__, _NAMES)
