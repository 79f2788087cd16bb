"""GP trees you can call: a primitive set with Python implementations (like DEAP's `gp.compile`).

    pset = function_set({"add": np.add, "sub": np.subtract, "mul": np.multiply},
                        inputs=["x"], constants={"one": 1.0})
    f = pset.compile(pset.parse("(add (mul x x) one)"))
    f(x=np.linspace(-1, 1, 5))   # array([2., 1.25, 1., 1.25, 2.])

One type (untyped GP). A function's arity is its `nin` (numpy ufuncs) or its number of
positional parameters; give `(callable, arity)` to say it. A compiled tree is one Python
expression, so calling it on numpy arrays evaluates every data point at once.
"""

from __future__ import annotations

import inspect
import keyword
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from evorobo.genomes.gp import Primitive, PrimitiveSet

__all__ = ["FunctionSet", "Program", "function_set"]


class Program:
    """A compiled tree: call it with the inputs as keywords (`f(x=X)`); `.text`, `.code`."""

    __slots__ = ("code", "text", "_fn")

    def __init__(self, code: np.ndarray, text: str, fn: Callable[..., Any]) -> None:
        self.code, self.text, self._fn = code, text, fn

    def __call__(self, **inputs: Any) -> Any:
        return self._fn(**inputs)

    def __repr__(self) -> str:
        return f"Program({self.text!r})"


class FunctionSet(PrimitiveSet):
    """A `PrimitiveSet` of one type whose primitives have Python implementations."""

    def __init__(self, functions: Mapping[str, Callable[..., Any] | tuple[Callable[..., Any], int]],
                 inputs: Iterable[str] = (), constants: Mapping[str, Any] | None = None,
                 type_name: str = "float") -> None:
        impls: list[tuple[str, Any]] = []  # ("f", function), ("x", input name), ("c", value)
        prims: list[Primitive] = []
        for name, spec in functions.items():
            fn, arity = spec if isinstance(spec, tuple) else (spec, _arity(spec, name))
            if not callable(fn) or int(arity) < 1:
                raise ValueError(f"function {name!r}: need a callable of arity >= 1")
            prims.append(Primitive(name, type_name, (type_name,) * int(arity)))
            impls.append(("f", fn))
        self.inputs = tuple(inputs)
        for name in self.inputs:
            if not name.isidentifier() or keyword.iskeyword(name):
                raise ValueError(f"input {name!r}: must be a Python identifier")
            prims.append(Primitive(name, type_name))
            impls.append(("x", name))
        for name, value in (constants or {}).items():
            prims.append(Primitive(name, type_name))
            impls.append(("c", value))
        if len(prims) == len(functions):
            raise ValueError("a function set needs at least one input or constant")
        super().__init__(prims, type_name)
        self.impls = tuple(impls)
        self._names = {i: f"_p{i}" for i in range(len(impls))}
        self._env = {f"_p{i}": v for i, (k, v) in enumerate(impls) if k != "x"}

    def expression(self, code: ArrayLike) -> str:
        """The tree as a Python expression over the inputs (functions named `_p<id>`)."""
        out: list[str] = []
        stack: list[int] = []
        for op in np.asarray(code).tolist():
            kind, value = self.impls[op]
            if kind == "f":
                out.append(f"{self._names[op]}(")
                stack.append(int(self.arity[op]))
                continue
            out.append(value if kind == "x" else self._names[op])
            while stack:
                stack[-1] -= 1
                if stack[-1]:
                    out.append(", ")
                    break
                stack.pop()
                out.append(")")
        return "".join(out)

    def compile(self, code: ArrayLike) -> Program:
        code = np.asarray(code)
        args = ", ".join(self.inputs)
        fn = eval(f"lambda {args}: {self.expression(code)}", dict(self._env))  # noqa: S307
        return Program(code, self.to_text(code), fn)


def function_set(functions: Mapping[str, Callable[..., Any] | tuple[Callable[..., Any], int]],
                 inputs: Iterable[str] = (), constants: Mapping[str, Any] | None = None,
                 type_name: str = "float") -> FunctionSet:
    """A callable primitive set: `functions` {name: callable or (callable, arity)}, `inputs`
    (terminal names passed as keywords when a tree is called), `constants` {name: value}."""
    return FunctionSet(functions, inputs, constants, type_name)


def _arity(fn: Callable[..., Any], name: str) -> int:
    nin = getattr(fn, "nin", None)
    if isinstance(nin, int):
        return nin
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        raise ValueError(f"function {name!r}: give (callable, arity)") from None
    return sum(p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) and p.default is p.empty
               for p in params)
