"""MLflow: one MLflow experiment per evorobo experiment (the same name), one MLflow run per
evorobo run (named `run-INDEX`, tagged `evorobo.experiment` and `evorobo.run`), a metric per
number at the generation as its step.

`where` is a folder (a local file store, `file:` + the folder's absolute path) or any tracking
URI (`http://...` for a server, `sqlite:///...` with the full `mlflow` package). MLflow 3 keeps
its file store in maintenance mode and refuses it unless `MLFLOW_ALLOW_FILE_STORE` is true: for
a folder this logger sets it (unless it is already set) so that the file store of
`mlflow-skinny` works (skinny has no SQLAlchemy, so no sqlite store). Read it with
`mlflow.tracking.MlflowClient("file:" + folder)` (the same variable set), or `mlflow ui
--backend-store-uri DIR`."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

from evorobo.loggers.base import Logger, require


def tracking_uri(where: str | os.PathLike[str]) -> str:
    """A tracking URI for `where` (a folder becomes a file store, allowed: see the module)."""
    text = str(where)
    if "://" in text or text.startswith("file:"):
        return text
    os.environ.setdefault("MLFLOW_ALLOW_FILE_STORE", "true")
    return "file:" + str(Path(text).resolve())


class MLflowLogger(Logger):
    """Writes each generation's scalars as MLflow metrics to the tracking store at `where`."""

    tracker = "mlflow"

    def __init__(self, where: str | os.PathLike[str]) -> None:
        require("mlflow")
        self.uri = tracking_uri(where)
        self._client: Any = None
        self._experiments: dict[str, str] = {}
        self._runs: dict[tuple[str, int], str] = {}

    @property
    def client(self) -> Any:
        if self._client is None:
            from mlflow.tracking import MlflowClient

            self._client = MlflowClient(tracking_uri=self.uri)
        return self._client

    def run_id(self, experiment: str, run: int) -> str:
        """The MLflow run of (experiment, run): found by its tags, else made."""
        key = (experiment, int(run))
        if key in self._runs:
            return self._runs[key]
        c = self.client
        exp_id = self._experiments.get(experiment)
        if exp_id is None:
            found = c.get_experiment_by_name(experiment)
            exp_id = found.experiment_id if found is not None else c.create_experiment(experiment)
            self._experiments[experiment] = exp_id
        hits = c.search_runs([exp_id], f"tags.`evorobo.run` = '{int(run)}'", max_results=1)
        if hits:
            rid = hits[0].info.run_id
        else:
            rid = c.create_run(exp_id, run_name=f"run-{int(run)}",
                               tags={"evorobo.experiment": experiment,
                                     "evorobo.run": str(int(run))}).info.run_id
        self._runs[key] = rid
        return rid

    def write(self, experiment: str, run: int, step: int, values: dict[str, float]) -> None:
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        self.client.log_batch(self.run_id(experiment, run),
                              metrics=[Metric(k, v, now, int(step)) for k, v in values.items()])

    def end(self, experiment: str, run: int) -> None:
        rid = self._runs.get((experiment, int(run)))
        if rid is not None:
            self.client.set_terminated(rid, "FINISHED")
