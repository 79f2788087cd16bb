"""The hooks through which a package adds commands to evorobo's command line without patching
it: a command opens its subcommands to others (`open_subcommands`), and a study adds to them in
its `add_commands(hooks)` (the study protocol, `evorobo.studies.protocol`), given a
`CommandHooks`.

The pursuit arena's command opens its subcommands (`evorobo pursuit WHAT`,
`evorobo.tasks.pursuit.cli`), and the symmetry study adds `show`, `classify`, `landscape` and
`census` to it; `evorobo bench WHAT` is open too (the modular study adds `bench parallel`).
"""

from __future__ import annotations

import argparse

__all__ = ["CommandHooks", "open_subcommands"]

_OPEN = "_evorobo_open_subcommands"  # where a parser keeps the subcommands it opens


def open_subcommands(parser: argparse.ArgumentParser,
                     subcommands: argparse._SubParsersAction) -> None:
    """Let other packages add subcommands to `parser`'s command (`CommandHooks.subcommands`)."""
    setattr(parser, _OPEN, subcommands)


class CommandHooks:
    """What a study's `add_commands` is given: the open commands of this command line."""

    def __init__(self, commands: argparse._SubParsersAction,
                 bench: argparse._SubParsersAction):
        self._commands = commands
        self.bench = bench
        """`evorobo bench WHAT`: `hooks.bench.add_parser(...)` adds a benchmark."""

    def subcommands(self, command: str) -> argparse._SubParsersAction:
        """The subcommands of the open command `command` (e.g. "pursuit"), to `add_parser` to;
        a command that is missing or not open is a TypeError naming it (a study's bug)."""
        parser = self._commands.choices.get(command)
        sub = getattr(parser, _OPEN, None) if parser is not None else None
        if sub is None:
            raise TypeError(f"evorobo {command}: no such command open to other packages "
                            f"(open: {', '.join(self.open()) or 'none'})")
        return sub

    def open(self) -> list[str]:
        """The commands open to other packages, in the command line's order."""
        return [name for name, p in self._commands.choices.items()
                if getattr(p, _OPEN, None) is not None]
