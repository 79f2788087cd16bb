"""The report with the studies' pages: `build_report` (`evorobo.build_report`) and the command
`evorobo report`. The report itself (`evorobo.report.site.build`) knows no study: the studies
floor gathers their pages (`evorobo.studies.registry.report_pages`) and hands them over.
(`evorobo reproduce`, every study then the report, is in `evorobo.studies.reproduce`.)"""

from __future__ import annotations

from pathlib import Path

from evorobo import options
from evorobo.options import dumps

DEFAULT_DB = options.STANDARD_DB
DEFAULT_OUT = Path("report")


def build_report(db: Path, out: Path, notes: list[str] | None = None,
                 quiet: bool = False) -> dict:
    """Write the report of `db` into `out` with every study's page (`evorobo.report.site.build`
    with the studies' pages); returns {"pages": [...], "notes": [...], "out": str}."""
    from evorobo.report.site import build
    from evorobo.studies.registry import report_pages

    skipped: list[str] = []
    pages = report_pages(skipped)
    return build(db, out, notes, quiet, pages=pages, skipped=skipped)


def register(commands, bench, study) -> None:
    """Register the `report` command."""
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

    result = build_report(args.db, args.out, quiet=args.quiet)
    if args.json:
        print(dumps({"out": str(args.out), "index": str(args.out / "index.html"),
                          "pages": result["pages"], "notes": result["notes"]}))
    elif not args.quiet:
        print(f"report: {len(result['pages'])} pages in {args.out}/ "
              f"(open {args.out / 'index.html'})", file=sys.stderr)
        for note in result["notes"]:
            print(f"  note: {note}", file=sys.stderr)
    return 0
