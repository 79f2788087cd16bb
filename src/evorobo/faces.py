"""Lazy package faces, public: a package's `__init__` names its public definitions and imports
each from its module the first time it is used, so importing the package stays light (the CLI
imports every study to list it). evorobo's own packages use it, and so may a plug-in package's
(the book's study faces, `evorobo_studies.symmetry` and `evorobo_studies.modular`, do):

    from evorobo.faces import lazy

    __getattr__, __dir__ = lazy(__name__, {"Name": "mypkg.module", ...})
"""

from evorobo._lazy import lazy

__all__ = ["lazy"]
