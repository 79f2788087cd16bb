"""Experiment configs: TOML files, `--set section.key=value` overrides, and typed validation.

`load_toml(path)` parses and `apply_overrides(raw, overrides)` overrides;
`evorobo.tasks.resolve.load_config` does both and `evorobo.tasks.resolve.resolve_config` validates
every key against frozen dataclasses and fills in defaults. Dataclass fields declare ranges and
choices through `param(...)`; `section(cls, raw, name)` turns a raw table into an instance, with
errors that name `section.key`. This module imports no other part of evorobo but `errors`.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from evorobo.errors import UserError

_MISSING = dataclasses.MISSING


def param(default: Any = _MISSING, *, min: float | None = None, max: float | None = None,
          min_open: bool = False, max_open: bool = False,
          choices: Sequence[Any] | Callable[[], Iterable[Any]] | None = None, help: str = "",
          omit_default: bool = False) -> Any:
    """A dataclass field with a range (`min`/`max`, inclusive unless `*_open`) or `choices` (a
    sequence, or a function returning one when asked: names that a registry may extend).
    `omit_default`: the resolved config records the key only when it differs from its default
    (a key added later then leaves the configs, and hashes, of older experiments unchanged)."""
    meta = {"min": min, "max": max, "min_open": min_open, "max_open": max_open,
            "choices": choices if choices is None or callable(choices) else tuple(choices),
            "help": help,
            "omit_default": omit_default}
    if isinstance(default, list | dict):
        raise TypeError("use a tuple default, not a mutable one")
    return dataclasses.field(default=default, metadata=meta)


MAX_CONFIG_BYTES = 1 << 20  # a config is a few KB: more is not a config (`run /dev/zero`)
MAX_NESTING = 32  # tables and arrays inside each other; evorobo's own configs nest 3 deep


def _nesting(obj: object) -> int:
    """How deep tables and arrays nest in `obj` (iterative: no recursion limit to hit)."""
    deepest, stack = 0, [(obj, 0)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, dict | list):
            if depth + 1 > MAX_NESTING:
                return depth + 1
            deepest = max(deepest, depth + 1)
            stack.extend((v, depth + 1) for v in (node.values() if isinstance(node, dict)
                                                  else node))
    return deepest


def _loads(text: str, where: str) -> dict[str, Any]:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:  # its message carries "(at line L, column C)"
        raise UserError(f"{where}: malformed TOML: {exc}") from None
    except RecursionError:
        raise UserError(f"{where}: malformed TOML: tables or arrays nested too deeply "
                        f"(at most {MAX_NESTING})") from None
    if _nesting(data) > MAX_NESTING:
        raise UserError(f"{where}: tables or arrays nested too deeply (at most {MAX_NESTING})")
    return data


def load_toml(path: str | Path) -> dict[str, Any]:
    """A config file as a dict; a missing, unreadable, oversized or malformed file is a one-line
    `UserError` naming it."""
    path = Path(path)
    try:
        with open(path, "rb") as f:  # a bounded read: a device or a huge file is no config
            data = f.read(MAX_CONFIG_BYTES + 1)
    except FileNotFoundError:
        raise UserError(f"{path}: no such config file") from None
    except IsADirectoryError:
        raise UserError(f"{path}: is a folder, not a config file") from None
    except OSError as exc:
        raise UserError(f"{path}: cannot read the config ({exc.strerror or exc})") from None
    if len(data) > MAX_CONFIG_BYTES:
        raise UserError(f"{path}: not a config: larger than {MAX_CONFIG_BYTES >> 20} MiB")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"{path}: cannot read the config (not UTF-8 text: {exc.reason} at "
                        f"byte {exc.start})") from None
    return _loads(text, str(path))


def parse_value(text: str) -> Any:
    """A `--set` value: a TOML value when it parses as one (1, 0.5, true, [1, 2], "x"), else
    the text itself as a string."""
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text
    except RecursionError:
        raise UserError(f"--set: the value {text[:40]!r}... nests too deeply (at most "
                        f"{MAX_NESTING})") from None
    if _nesting(value) > MAX_NESTING:
        raise UserError(f"--set: the value {text[:40]!r}... nests too deeply (at most "
                        f"{MAX_NESTING})")
    return value


def apply_overrides(raw: dict[str, Any], overrides: list[str] | None) -> dict[str, Any]:
    """Apply `section.key=value` overrides (nested keys allowed: a.b.c=v) to a copy of `raw`."""
    out = _deep_copy(raw)
    for item in overrides or []:
        if "\n" in item or "\r" in item:  # TOML would read a second line as more keys
            raise UserError(f"--set {item.splitlines()[0][:40]!r}...: a --set is one line "
                            f"(it holds a line break); put longer values in the config file")
        if "=" not in item:
            raise UserError(f"--set {item!r}: expected section.key=value")
        key, value = item.split("=", 1)
        parts = [p.strip() for p in key.strip().split(".")]
        if len(parts) < 2 or not all(parts):
            raise UserError(f"--set {item[:60]!r}: the key must look like section.key")
        if len(parts) > MAX_NESTING:
            raise UserError(f"--set {item[:40]!r}...: the key nests too deeply (at most "
                            f"{MAX_NESTING})")
        node = out
        for depth, p in enumerate(parts[:-1]):
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise UserError(f"--set {item!r}: {'.'.join(parts[:depth + 1])} is not a table")
            node = nxt
        node[parts[-1]] = parse_value(value.strip())
    return out


def _deep_copy(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _deep_copy(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_deep_copy(v) for v in obj]
    return obj


def section(cls: type[Any], raw: object, name: str, skip: tuple[str, ...] = ()) -> Any:
    """Validate the table `raw` against the dataclass `cls`; errors name `name.key`.

    Keys in `skip` (e.g. "kind") are accepted and ignored. After construction, a `validate()`
    method on the instance (if any) runs cross-field checks; it raises UserError itself.
    """
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise UserError(f"{name}: expected a table, found {_show(raw)}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    hints = typing.get_type_hints(cls)
    for key in raw:
        if key not in fields and key not in skip:
            known = ", ".join(sorted(fields)) or "none"
            raise UserError(f"{name}.{key}: unknown key (known keys: {known})")
    values: dict[str, Any] = {}
    for fname, f in fields.items():
        where = f"{name}.{fname}"
        if fname in raw:
            values[fname] = _check(raw[fname], hints[fname], f.metadata, where)
        elif f.default is _MISSING and f.default_factory is _MISSING:
            sub = _dataclass_of(hints[fname])
            if sub is not None:
                values[fname] = section(sub, {}, where)
            else:
                raise UserError(f"{where}: missing (required)")
    try:
        obj = cls(**values)
    except (TypeError, ValueError) as exc:
        raise UserError(f"{name}: {exc}") from None
    check = getattr(obj, "validate", None)
    if callable(check):
        check()
    resolve = getattr(obj, "resolved", None)  # e.g. a file path made absolute and hashed
    if callable(resolve):
        obj = resolve()
    return obj


def _dataclass_of(tp: object) -> type[Any] | None:
    return tp if isinstance(tp, type) and dataclasses.is_dataclass(tp) else None


def _show(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return repr(v)
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "an array"
    return repr(v)


def check_value(value: object, tp: Any, meta: Mapping[str, Any] | None, where: str) -> Any:
    """`value` checked against the type `tp` and a `param(...)` field's metadata `meta` (its
    range or choices), a float made float; an error names `where` (a key, or an option)."""
    return _check(value, tp, meta, where)


def _check(value: Any, tp: Any, meta: Mapping[str, Any] | None, where: str) -> Any:
    sub = _dataclass_of(tp)
    if sub is not None:
        return section(sub, value, where)
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args: Sequence[Any] = [a for a in typing.get_args(tp) if a is not type(None)]
        arrays = [a for a in args if typing.get_origin(a) is tuple]
        if len(args) == 2 and len(arrays) == 1 and type(None) not in typing.get_args(tp):
            # `float | tuple[float, ...]`: a number or an array of them (per-gene bounds)
            one = arrays[0] if isinstance(value, list | tuple) else args[args[0] is arrays[0]]
            return _check(value, one, meta, where)
        if len(args) != 1:
            raise TypeError(f"{where}: only `T | None` and `T | tuple[T, ...]` unions are "
                            f"supported")
        # TOML has no null: "none" (any case) stands for None in a --set or a file.
        if value is None or (isinstance(value, str) and value.lower() == "none"):
            return None
        return _check(value, args[0], meta, where)
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, list | tuple):
            raise UserError(f"{where}: expected an array, found {_show(value)}")
        item_tp = args[0]
        if len(args) != 2 or args[1] is not Ellipsis:
            if len(args) != len(value):
                raise UserError(f"{where}: expected {len(args)} values, found {len(value)}")
            return tuple(_check(v, a, meta, f"{where}[{i}]")
                         for i, (a, v) in enumerate(zip(args, value)))
        return tuple(_check(v, item_tp, meta, f"{where}[{i}]") for i, v in enumerate(value))
    if tp is bool:
        if not isinstance(value, bool):
            raise UserError(f"{where}: expected true or false, found {_show(value)}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise UserError(f"{where}: expected an integer, found {_show(value)}")
    elif tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise UserError(f"{where}: expected a number, found {_show(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise UserError(f"{where}: expected a finite number, found {value}")
    elif tp is str:
        if not isinstance(value, str):
            raise UserError(f"{where}: expected a string, found {_show(value)}")
    elif tp is Any:
        return value
    else:
        raise TypeError(f"{where}: unsupported field type {tp!r}")
    choices = choices_of(meta)
    if choices is not None and value not in choices:
        raise UserError(f"{where}: must be one of {', '.join(map(str, choices))}; found "
                        f"{_show(value)}")
    meta = meta or {}
    lo = meta.get("min")
    hi = meta.get("max")
    if lo is not None and (value < lo or (meta["min_open"] and value == lo)):
        op = ">" if meta["min_open"] else ">="
        raise UserError(f"{where}: must be {op} {lo}, found {value}")
    if hi is not None and (value > hi or (meta["max_open"] and value == hi)):
        op = "<" if meta["max_open"] else "<="
        raise UserError(f"{where}: must be {op} {hi}, found {value}")
    return value


def to_dict(obj: Any) -> dict[str, Any]:
    """A config dataclass as a JSON-able dict (tuples become lists)."""
    def conv(v: Any) -> Any:
        if dataclasses.is_dataclass(v):
            return {f.name: conv(getattr(v, f.name)) for f in dataclasses.fields(v)
                    if not (f.metadata.get("omit_default") and getattr(v, f.name) == f.default)}
        if isinstance(v, tuple | list):
            return [conv(x) for x in v]
        return v
    return conv(obj)


# -- key tables (`evorobo config show`, docs/config-keys.md) -------------------------------------


def _toml(v: object) -> str:
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, float):
        return repr(round(v, 12))
    if isinstance(v, tuple | list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return str(v)


def _type_name(tp: Any) -> str:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 2:
            return f"{_type_name(args[0])} or {_type_name(args[1])}"
        return f"{_type_name(args[0])} or none"
    if origin is tuple:
        return "array"
    return getattr(tp, "__name__", str(tp))


def _num(v: float) -> str:
    return str(v) if isinstance(v, int) else f"{v:.12g}"


def choices_of(meta: Mapping[str, Any] | None) -> tuple[Any, ...] | None:
    """The choices of a `param(...)` field's metadata `meta` (None: any value in its range)."""
    choices = meta.get("choices") if meta else None
    return tuple(choices()) if callable(choices) else choices


def _range(meta: dict[str, Any]) -> str:
    choices = choices_of(meta)
    if choices is not None:
        return "one of " + ", ".join(map(str, choices))
    lo, hi = meta.get("min"), meta.get("max")
    if lo is not None and hi is not None:
        return (f"{'(' if meta['min_open'] else '['}{_num(lo)}, {_num(hi)}"
                f"{')' if meta['max_open'] else ']'}")
    if lo is not None:
        return f"{'>' if meta['min_open'] else '>='} {_num(lo)}"
    if hi is not None:
        return f"{'<' if meta['max_open'] else '<='} {_num(hi)}"
    return ""


def describe(cls: type[Any]) -> list[dict[str, str]]:
    """One row per `[section]` key of the dataclass `cls`: key, type, default, range, help
    (from its `param(...)` declaration)."""
    hints = typing.get_type_hints(cls)
    rows = []
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        meta = dict(f.metadata) if f.metadata else {}
        meta.setdefault("min_open", False)
        meta.setdefault("max_open", False)
        default = "(required)" if f.default is _MISSING else _toml(f.default)
        rows.append({"key": f.name, "type": _type_name(hints[f.name]), "default": default,
                     "range": _range(meta), "help": " ".join(str(meta.get("help", "")).split())})
    return rows


def key_table(cls: type[Any]) -> str:
    """The keys of `cls` as a Markdown table."""
    def cell(text: str) -> str:
        return text.replace("|", "\\|")

    lines = ["| key | type | default | range | help |", "| --- | --- | --- | --- | --- |"]
    for r in describe(cls):
        lines.append(f"| `{r['key']}` | {r['type']} | `{cell(r['default'])}` | "
                     f"{cell(r['range'])} | {cell(r['help'])} |")
    return "\n".join(lines)
