"""Existence and rates of the modular findings, said apart (issue 31, item 5).

    python tools/modular_rates.py \
        --main docs/figures/modular/modular-plane-summary.json \
        --main docs/figures/modular/modular-stairs-summary.json --out results/modular-rates

Two tables. *Found at all*: per task and reading, the first budget at which an evolved run's
best shows the finding, its rate over runs at each budget with the Clopper-Pearson interval,
and whether any hand-built run's best shows it (`handbuilt_report.existence`, from the
hand-built summary: `--handbuilt`, default the package's stored copy). *Reconciled*: each
`--main` experiment's finding rate as its own table has it (the study's reading, simulator and
detectors when it ran) beside its runs' bests re-measured now, as the hand-built table has them
(rest, motion, either reading), run by run with the cause of each difference
(`handbuilt_report.reconcile`; one episode a run, in the hand-built summary's task set-up).
Writes OUT/rates.json and OUT/rates.md and prints the Markdown. Bad input: one line, exit 2,
nothing written.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    from evorobo.errors import UserError

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--main", type=Path, action="append", default=[],
                    help="an evolved experiment's NAME-summary.json (repeatable)")
    ap.add_argument("--handbuilt", type=Path, default=None,
                    help="a handbuilt-summary.json (default: the package's stored copy)")
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args(argv)
    try:
        return run(a)
    except UserError as exc:
        print(f"modular_rates: error: {exc}", file=sys.stderr)
        return 2


def run(a) -> int:
    from evorobo.errors import UserError
    from evorobo.files import check_output_dir, ensure_dir
    from evorobo.options import dumps
    from evorobo.tasks.modular.body import Body
    from evorobo_studies.modular.handbuilt import report as hr
    from evorobo_studies.modular.handbuilt.analysis import STORED, load_summary

    built = load_summary(a.handbuilt or STORED)
    if "bodies" not in built:
        raise UserError(f"--handbuilt {a.handbuilt}: not a hand-built summary")
    mains = [load_summary(p) for p in a.main]
    for p, m in zip(a.main, mains):
        if "bodies" in m:
            raise UserError(f"--main {p}: a hand-built summary, not an evolved experiment's")
    check_output_dir(a.out)
    t0, c0 = time.perf_counter(), time.process_time()
    exist = [row for arena in ("plane", "stairs") if arena in built["arenas"]
             for row in hr.existence(built, arena)]
    recs = []
    for m in mains:
        task = hr._task(built["arenas"][m["arena"]]["task"])
        descs = []
        for e in m["runs"]:
            descs.append(hr.measure(Body.from_json(e["best_body"]), task))
            print(f"{m['experiment']} run {e['run']}: re-measured", file=sys.stderr, flush=True)
        recs.append(hr.reconcile(m, descs))
    text = ("Found at all, and how often\n\n" + hr.existence_markdown(exist)
            + ("\nThe rates reconciled\n\n" + hr.reconcile_markdown(recs) if recs else ""))
    out = {"existence": exist, "reconcile": recs,
           "cpu_seconds": time.process_time() - c0, "wall_seconds": time.perf_counter() - t0}
    ensure_dir(a.out)
    (a.out / "rates.json").write_text(dumps(out, indent=1))
    (a.out / "rates.md").write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
