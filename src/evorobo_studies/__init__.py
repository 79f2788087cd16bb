"""The book: the studies that come with evorobo (memory, symmetry, modular, jefferson,
baseline), each a package registered in the `evorobo.studies` entry-point group of evorobo's
pyproject.toml, as a study of any other package is.

The book stands on the engine's public names only (tests/test_layers.py checks it; "public" is
defined in docs/architecture.md, "The engine and the book"), and the engine never imports it:
the CLI, `evorobo reproduce` and the report find each study through the registry
(`evorobo.studies.registry`). `data/` holds the stored results the studies' pages show beside
a database's (the full symmetry study, its landscape, the hand-built modular robots).
"""
