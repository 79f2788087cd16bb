"""`evorobo report`: the static HTML report of a results database (`evorobo reproduce`, every
study then the report, is in `evorobo.studies.cli`)."""

from __future__ import annotations

from pathlib import Path

from evorobo import options
from evorobo.options import dumps

DEFAULT_DB = options.STANDARD_DB
DEFAULT_OUT = Path("report")


def register(commands, bench, study) -> None:
    p = commands.add_parser("report", help="write the static HTML report of a results database",
                            description="Write a static HTML site (opens from the file system, "
                                        "no server): headline tables, figures, replays.")
    options.add_db(p)
    p.add_argument("--out", type=Path, default=DEFAULT_OUT,
                   help=f"report folder (default {DEFAULT_OUT}/)")
    options.add_quiet(p)
    options.add_json(p, "the pages written and the notes")
    p.set_defaults(func=_report)


def _report(args) -> int:
    import sys

    from evorobo.report.site import build

    result = build(args.db, args.out, quiet=args.quiet)
    if args.json:
        print(dumps({"out": str(args.out), "index": str(args.out / "index.html"),
                          "pages": result["pages"], "notes": result["notes"]}))
    elif not args.quiet:
        print(f"report: {len(result['pages'])} pages in {args.out}/ "
              f"(open {args.out / 'index.html'})", file=sys.stderr)
        for note in result["notes"]:
            print(f"  note: {note}", file=sys.stderr)
    return 0
