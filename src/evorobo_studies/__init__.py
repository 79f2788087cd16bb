"""The book: the studies that come with evorobo (memory, symmetry, modular, jefferson,
baseline), each a package registered in the `evorobo.studies` entry-point group of evorobo's
pyproject.toml (`evorobo_studies.SLUG.study:STUDY`), as a study of any other package is.

The book stands on the engine's public names only (tests/test_layers.py checks it; "public" is
defined in docs/architecture.md, "The engine and the book", with the shape every study has),
and the engine never imports it: the CLI, `evorobo reproduce` and the report find each study
through the registry (`evorobo.studies.registry`). Each study keeps beside its code, in its
`data/` (or its side investigation's), the stored results its page shows beside a database's
(the full symmetry study, its landscape, the hand-built and re-scored modular robots).
"""

from __future__ import annotations

__all__ = ["on_call"]


def on_call(target: str):
    """A `Study` method that is `target` (`"package.module:function"`), imported the first time
    it is called and called with the method's arguments: a study's class names its page and
    its extra commands so, keeping its module light (the CLI imports every study to list it).
    """
    module, _, name = target.partition(":")

    def method(self, *args, **kwargs):
        from importlib import import_module

        return getattr(import_module(module), name)(*args, **kwargs)

    method.__doc__ = f"`{target}` (imported on first use)."
    return method
