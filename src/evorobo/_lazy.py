"""Lazy public names for package `__init__` modules (keeps `evorobo` start-up fast).

    __all__ = [...]
    __getattr__, __dir__ = lazy(__name__, {"Name": "evorobo.module", ...})

`Name` is imported from its module the first time it is used.
"""

from __future__ import annotations

import importlib


def lazy(package: str, names: dict[str, str]):
    """A module `__getattr__` that imports `names` (attribute -> "module[:attr]") on first use, so
    `import evorobo` stays light."""
    def __getattr__(name: str):
        where = names.get(name)
        if where is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module, _, attr = where.partition(":")
        value = importlib.import_module(module)
        value = getattr(value, attr or name) if attr or module != f"{package}.{name}" else value
        import sys

        setattr(sys.modules[package], name, value)
        return value

    def __dir__():
        import sys

        return sorted(set(vars(sys.modules[package])) | set(names))

    return __getattr__, __dir__
