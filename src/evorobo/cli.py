"""The `evorobo` command line.

Each area of the package registers its own commands through a small `register` function in its
`cli` module, so this file stays a table of contents. Heavy imports (numba kernels, MuJoCo) happen
inside the command handlers, never at start-up.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from evorobo import __version__
from evorobo.errors import UserError

# Modules with `register(commands, bench, study)`; a module that is missing is skipped so the
# CLI works while an area is being built.
AREAS = [
    "evorobo.tasks.ant.cli",
    "evorobo.bench.cli",
    "evorobo.runs.cli",
    "evorobo.stats.cli",
    "evorobo.tasks.pursuit.cli",
    "evorobo.tasks.cli",
    "evorobo.studies.cli",
    "evorobo.studies.report_site",
    "evorobo.loggers.cli",
]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit status 2, like every other bad input
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The `evorobo` command line: every command and its options, registered by the floors that own
    them."""
    parser = _Parser(
        prog="evorobo",
        description="evorobo: evolve robot bodies and controllers, run batches of evolutionary "
        "runs, and analyse them with statistics you can publish.",
        epilog="Every command that reads or writes results uses one database: --db PATH, "
        "default $EVOROBO_DB, else results/evorobo.db. Shared options mean the same "
        "everywhere: --workers N (default 1), --quiet (no progress or status), --json (the "
        "result as JSON on stdout), --set SECTION.KEY=VALUE (config overrides), --seed N. "
        "Progress and status go to stderr, results to stdout.",
    )
    parser.add_argument("--version", action="version", version=f"evorobo {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    commands.required = True
    bench_p = commands.add_parser("bench", help="benchmarks against peers (prints JSON)")
    bench = bench_p.add_subparsers(dest="bench", metavar="WHAT", parser_class=_Parser)
    bench.required = True
    study_p = commands.add_parser("study", help="run one of the source text's studies")
    study = study_p.add_subparsers(dest="study", metavar="STUDY", parser_class=_Parser)
    study.required = True
    for name in AREAS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue
        module.register(commands, bench, study)
    return parser


# Path options, checked before any command starts its work (a name too long for the file
# system, a symbolic-link loop: one line, not an OSError minutes later).
PATH_OPTIONS = ("db", "out", "trace", "config", "programs", "fsm", "plot")


# Commands that create the --db database when it is missing.
CREATE_DB = ("run", "study", "reproduce")


def _check_paths(args) -> None:
    from evorobo.files import check_db_folder, check_output_dir, check_path

    for dest in PATH_OPTIONS:
        value = getattr(args, dest, None)
        if value is not None and str(value) != "-":
            check_path(value, dest if dest == "config" else f"--{dest}")
    if getattr(args, "db", None) is not None:
        check_db_folder(args.db, create=args.command in CREATE_DB)
    out = getattr(args, "out", None)
    if args.command == "study" and out is not None:  # a folder, checked before the study runs
        check_output_dir(out)


ERROR_CHARS = 800  # the longest error line shown whole


def _error(exc: BaseException) -> str:
    from evorobo.display import shown

    msg = shown(" ".join(str(exc).splitlines()))
    # a message that quotes a whole input stays one readable line; one that names a few long
    # paths (a changed module's stored and current file) is shown whole
    if len(msg) > ERROR_CHARS:
        msg = msg[:ERROR_CHARS - 120] + " ... " + msg[-100:]
    return msg


def main(argv: list[str] | None = None) -> int:
    """Run the `evorobo` command line (`argv`, default sys.argv); returns the exit status (2
    for bad input, 130 or 143 after a signal)."""
    from evorobo import signals

    with signals.handled():
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
            from evorobo.runs.provenance import set_command

            set_command(["evorobo", *(sys.argv[1:] if argv is None else argv)])
            _check_paths(args)
            status = int(args.func(args) or 0)
            sys.stdout.flush()  # all of the output written while a signal is still ours
            return status
        except UserError as exc:
            print(f"evorobo: error: {_error(exc)}", file=sys.stderr)
            return exc.exit_code
        except signals.Terminated:
            print(signals.message(15), file=sys.stderr)
            return signals.exit_status(15)
        except KeyboardInterrupt:
            print("evorobo: interrupted", file=sys.stderr)
            return 130
        except BrokenPipeError:
            return 0
        except SystemError as exc:  # a signal that landed inside compiled code
            found = signals.interrupt_in(exc)
            if found is None:
                raise
            term = isinstance(found, signals.Terminated)
            print(signals.message(15) if term else "evorobo: interrupted", file=sys.stderr)
            return signals.exit_status(15) if term else 130
        except MemoryError:
            print("evorobo: error: out of memory (a population, genome or table larger than "
                  "this machine holds: lower evolution.population or the genome's size)",
                  file=sys.stderr)
            return 2
        except OSError as exc:  # a full or read-only disk met while writing an output
            from evorobo.files import OS_ERRORS, os_error_text

            if exc.errno not in OS_ERRORS:
                raise
            where = f"{exc.filename}: " if exc.filename else ""
            print(f"evorobo: error: {_error(where + os_error_text(exc))}", file=sys.stderr)
            return 2


if __name__ == "__main__":
    raise SystemExit(main())
