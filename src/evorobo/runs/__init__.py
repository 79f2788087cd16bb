"""Batches of runs and their results store.

- `store.Store(path)`: the SQLite results file (WAL). Tables: `meta` (app marker, schema
  version), `experiments` (name, resolved config JSON, its hash, package version), `runs`
  (index, seed, status pending/running/done, claim holder and lease, timings, best fitness,
  first success generation, generations run, evaluations, best genome as JSON and text),
  `generations` (per-generation statistics), `elites` (each generation's best and the final
  top k, genome JSON + text + fitness), `checkpoints` (JSON meta + `np.savez` arrays, never
  pickle) and `segments` (an audit log: one row per committed segment). pandas loaders:
  `experiments()`, `runs()`, `generations()`, `elites()`, `segments()`.
- `batch.run_experiment(config, db, workers, executor, scheduler, quiet, segment_generations)`:
  runs or resumes an experiment; the only writer of the store. The runner itself is
  `runner.Runner` (a method per step), with `claims`, `progress` and `failures` beside it.
- `executors`: the `Executor` protocol and its three: in-process, local process pool (spawn),
  Dask (a given scheduler or a local cluster); `SpooledPool`, the one process pool of the
  runner and of the evaluation helpers (`evalpool`).
- `export`: CSV / JSON / Parquet export and the `status` summary.
- `cli`: `evorobo run`, `evorobo status`, `evorobo export`.

Design choices (all parameters): a segment is 10 generations
(`--segment`); a claim's lease is 60 s, renewed every 15 s by a heartbeat thread, and a claim
whose holder process on this host has died is free at once; a segment whose worker died is
resubmitted up to 10 times; the same experiment name with a different config (ignoring
`experiment.runs`: more runs extend a batch) is refused.
"""

from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "run_experiment": "evorobo.runs.batch",
    "Store": "evorobo.runs.store",
}
__all__ = ["run_experiment", "Store"]

# Static tools (mypy, pyright, editors) read TYPE_CHECKING as true and see the names
# imported; at run time each is imported on first use (`evorobo._lazy`), so importing
# the package stays light. (A constant, so that the package does not import typing.)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from evorobo.runs.batch import run_experiment
    from evorobo.runs.store import Store
else:
    __getattr__, __dir__ = lazy(__name__, _NAMES)
