"""`evorobo config show KIND`: every key of a task, a genome kind or a section, with default,
range and help, from the `param(...)` declarations (the same text as docs/config-keys.md)."""

from __future__ import annotations

import types
from typing import TYPE_CHECKING

from evorobo.errors import UserError

if TYPE_CHECKING:
    import argparse

SECTIONS = ("experiment", "evolution")
BUILTIN_ORDER = ("ant", "pursuit", "modular", "external")


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction,
             study: argparse._SubParsersAction) -> None:
    """Register the `config show` command."""
    p = commands.add_parser("config", help="describe config keys (defaults, ranges, help)")
    sub = p.add_subparsers(dest="config_command", metavar="ACTION", parser_class=type(p))
    sub.required = True
    s = sub.add_parser("show", help="every key of a task, genome kind or section (Markdown)",
                       description="Print the keys of a task kind (ant, pursuit, modular, or "
                       "your own: a dotted module path or an entry point) with each genome kind "
                       "it takes, of a generic genome kind (gp, fsm, vector), or of a section "
                       "(experiment, evolution). --all prints docs/config-keys.md.")
    s.add_argument("kind", nargs="?", metavar="KIND", help="task kind, genome kind or section")
    s.add_argument("--all", action="store_true", help="every section, built-in task and genome")
    s.set_defaults(func=_show)


def _show(args) -> int:
    if args.all == (args.kind is not None):
        raise UserError("config show: give a KIND or --all")
    print(reference() if args.all else describe_kind(args.kind), end="")
    return 0


def _block(title: str, cls, doc: str | None = None) -> str:
    from evorobo.config import key_table

    if doc is None:
        doc = " ".join((cls.__doc__ or "").split())
        if doc.startswith(f"{cls.__name__}("):  # the dataclass's generated signature
            doc = ""
    return f"### {title}\n\n" + (f"{doc}\n\n" if doc else "") + key_table(cls) + "\n\n"


def section_text(name: str) -> str:
    """The keys of a config section (`experiment`, `evolution`) as Markdown."""
    from evorobo.evolve.loop import EvolutionParams
    from evorobo.evolve.run_contract import ExperimentConfig

    cls = {"experiment": ExperimentConfig, "evolution": EvolutionParams}[name]
    return _block(f"[{name}]", cls)


def strategies_with_keys(builtin: bool = False) -> tuple[str, ...]:
    """The strategies that have `[strategy]` keys (`builtin`: only those that come with
    evorobo, as docs/config-keys.md lists them)."""
    from evorobo.evolve.strategies import registry

    return tuple(n for n in (registry.BUILTIN if builtin else registry.names())
                 if registry.config_class(n) is not None)


def strategy_text(name: str) -> str:
    """The `[strategy]` keys of strategy `name` as Markdown."""
    from evorobo.evolve.strategies import registry

    strategy = registry.get(name)
    cls = strategy.config_class
    shared = ", ".join(f"`{k}`" for k in registry.SHARED_KEYS)
    variation = ", ".join(f"`{k}`" for k in registry.VARIATION_KEYS)
    uses = getattr(cls, "uses_variation", None)
    if not callable(uses):
        also = ""
    elif strategy.config_note:
        also = strategy.config_note.format(variation=variation)
    else:
        also = f", {variation}"
    reads = (f"It reads these `[evolution]` keys, shared with the GA by design: {shared}"
             f"{also}; a config that gives any other `[evolution]` key a value other than "
             "its default is refused.\n\n")
    return _block(f'[strategy] with evolution.strategy = "{name}"', cls).rstrip("\n") + \
        "\n\n" + reads


def genome_text(kind: str, cls: type) -> str:
    """The `[genome]` keys of genome kind `kind` (its config class `cls`) as Markdown."""
    return _block(f'[genome] kind = "{kind}"', cls)


def task_text(kind: str) -> str:
    """The `[task]` keys of task `kind`, with the genome kinds it takes, as Markdown."""
    from evorobo.tasks.resolve import genome_kinds, task_module

    task = task_module(kind)
    kinds = genome_kinds(task)
    doc = task.__doc__ if isinstance(task, types.ModuleType) else None  # not a class's
    doc = (doc or "").strip().split("\n\n")[0]
    head = f"## task `{kind}`\n\n" + (" ".join(doc.split()) + "\n\n" if doc else "")
    direction = getattr(task, "MAXIMIZE", None)
    label = getattr(task, "FITNESS_LABEL", None)
    if direction is not None or label:
        what = label or "fitness"
        head += f"Fitness: {what}" + (
            "" if direction is None else f", {'maximised' if direction else 'minimised'}") + ".\n"
    head += f"Genome kinds: {', '.join(kinds)} (default {next(iter(kinds))}).\n\n"
    out = head + _block(f'[task] kind = "{kind}"', task.TaskConfig, doc="")
    for g, cls in kinds.items():
        out += genome_text(g, cls)
    return out


def describe_kind(kind: str) -> str:
    """The keys of a section, strategy, genome kind or task, whichever `kind` names, as
    Markdown."""
    from evorobo.genomes.configs import GENOME_KINDS

    if kind in SECTIONS:
        return section_text(kind)
    if kind in strategies_with_keys():
        return strategy_text(kind)
    if kind in GENOME_KINDS:
        return genome_text(kind, GENOME_KINDS[kind])
    try:
        return task_text(kind)
    except UserError as exc:
        if "unknown task" not in str(exc) or "." in kind or ":" in kind:
            raise
    from evorobo.tasks.registry import known_tasks
    from evorobo.tasks.resolve import genome_kinds, task_module

    for name in BUILTIN_ORDER:  # a genome kind that only a built-in task has (messy)
        kinds = genome_kinds(task_module(name))
        if kind in kinds:
            return genome_text(kind, kinds[kind]) + f"(a genome kind of task {name})\n"
    raise UserError(f"config show: unknown KIND {kind!r} (sections: {', '.join(SECTIONS)}; "
                    f"genome kinds: {', '.join(GENOME_KINDS)}; tasks: "
                    f"{', '.join(known_tasks())} or a module of your own)")


def reference() -> str:
    """docs/config-keys.md: every section, generic genome kind and built-in task."""
    from evorobo.genomes.configs import GENOME_KINDS

    out = ["# Config keys\n\n",
           "Generated by `evorobo config show --all` from the `param(...)` declarations; "
           "`evorobo config show KIND` prints one task (yours too), genome kind or section. A "
           "test checks that this page is the command's output.\n\n",
           "## Sections\n\n", section_text("experiment"), section_text("evolution"),
           *(strategy_text(k) for k in strategies_with_keys(builtin=True)),
           "## Generic genome kinds\n\n"]
    out += [genome_text(k, cls) for k, cls in GENOME_KINDS.items()]
    out += [task_text(k) for k in BUILTIN_ORDER]
    return "".join(out).rstrip("\n") + "\n"
