"""A study of your own in one file: a `Study` subclass (evorobo.studies.protocol.Study), the one
file to copy for a new study (docs/architecture.md, "Where a change goes").

Register it in your package's pyproject.toml, and `evorobo study few-states`, `evorobo
reproduce` and the report's page `study-few-states.html` find it:

    [project.entry-points."evorobo.studies"]
    few-states = "mypkg.own_study:STUDY"

It runs FSM ants of 2 and 4 states on Santa Fe into the results database (resuming what is
there), prints the best food eaten of each, and gives the report a page with one table. A study
with presets, a plan and an analysis of several files is built on the study driver instead
(`evorobo.studies.driver`, docs/tutorial.md section 9).
"""

from __future__ import annotations

from evorobo.studies.protocol import Study

STATES = (2, 4)


def config(states: int, quick: bool) -> dict:
    """The raw config of the experiment of `states`-state machines."""
    return {"experiment": {"name": f"few-states-{states}", "seed": 4, "runs": 2},
            "task": {"kind": "ant", "trail": "santafe", "steps": 200},
            "genome": {"kind": "fsm", "states": states},
            "evolution": {"population": 20 if quick else 100,
                          "generations": 2 if quick else 20, "top_k": 2}}


class FewStates(Study):
    """How few states does an FSM ant need? Two sizes, the best food eaten of each."""

    def __init__(self):
        super().__init__("few-states", "FSM ants of 2 and 4 states on Santa Fe",
                         title="Few states: FSM ants of 2 and 4 states",
                         prefixes=("few-states-",), reproduce=True)

    def add_arguments(self, parser) -> None:
        from evorobo import options

        parser.add_argument("--quick", action="store_true", help="small runs (seconds)")
        options.add_db(parser)
        options.add_workers(parser)
        options.add_quiet(parser)

    def run(self, args) -> int:
        import evorobo

        for states in STATES:
            cfg = evorobo.resolve_config(config(states, args.quick))
            evorobo.run_experiment(cfg, args.db, workers=args.workers, quiet=args.quiet)
        with evorobo.Store(args.db) as store:
            runs = store.runs()
        for states in STATES:
            mine = runs[runs["experiment"] == f"few-states-{states}"]
            print(f"{states} states: best food {mine['best_fitness'].max():g} "
                  f"({len(mine)} runs)")
        return 0

    def report_page(self, db, names, data, figdir) -> dict:
        from evorobo.report.blocks import generic_table

        return {"tables": [generic_table(names, data, "FSM ants by size")],
                "findings": [f"{len(names)} experiments of few-state ants"]}


STUDY = FewStates()
