"""Lazy public names for package `__init__` modules (keeps `evorobo` start-up fast).

    _NAMES = {"Name": "evorobo.module", ...}
    __all__ = ["Name", ...]

    TYPE_CHECKING = False
    if TYPE_CHECKING:
        from evorobo.module import Name
    else:
        __getattr__, __dir__ = lazy(__name__, _NAMES)

`Name` is imported from its module the first time it is used. Static tools (mypy, pyright,
editors) read `TYPE_CHECKING` as true, so they see the names imported and no `__getattr__`
(which would make every attribute of the package look real); tests/test_public_api.py checks
that `__all__` and the imports are `_NAMES`.
"""

from __future__ import annotations

import importlib

TYPE_CHECKING = False  # as in the faces: no import of typing at start-up
if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any


def lazy(package: str, names: dict[str, str]
         ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """A module `__getattr__` that imports `names` (attribute -> "module[:attr]") on first use, so
    `import evorobo` stays light, and the `__dir__` that lists them."""
    def __getattr__(name: str) -> Any:
        where = names.get(name)
        if where is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module, _, attr = where.partition(":")
        value = importlib.import_module(module)
        value = getattr(value, attr or name) if attr or module != f"{package}.{name}" else value
        import sys

        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        import sys

        return sorted(set(vars(sys.modules[package])) | set(names))

    return __getattr__, __dir__
