"""Weights & Biases, offline: one W&B run per evorobo run (`project`, grouped by the experiment,
named `EXPERIMENT/run-INDEX`, its config the experiment's name and the run's index), each
generation logged at its step. Offline only (`mode="offline"`, nothing sent): the runs are files
under `DIR/wandb/offline-run-*`; `wandb sync DIR/wandb/offline-run-*` uploads them later if you
want."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from evorobo.errors import UserError
from evorobo.loggers.base import Logger, require


class WandbLogger(Logger):
    """Writes each generation's scalars to offline W&B runs under `folder`."""

    tracker = "wandb"

    def __init__(self, folder: str | os.PathLike[str], project: str = "evorobo") -> None:
        wandb = require("wandb")
        found = tuple(int(p) for p in wandb.__version__.split(".")[:3] if p.isdigit())
        if found < (0, 19, 10):  # several runs open at once: reinit="create_new"
            raise UserError(f"the W&B logger needs wandb 0.19.10 or later (found "
                            f"{wandb.__version__}): pip install -U 'wandb>=0.19.10'")
        self.folder = Path(folder).resolve()  # absolute: W&B's service has a cwd of its own
        self.project = str(project)
        self._runs: dict[tuple[str, int], Any] = {}

    def _run(self, experiment: str, run: int) -> Any:
        key = (experiment, int(run))
        r = self._runs.get(key)
        if r is None:
            import wandb

            self.folder.mkdir(parents=True, exist_ok=True)
            settings = wandb.Settings(mode="offline", silent=True, console="off",
                                      x_disable_stats=True, disable_git=True, save_code=False)
            r = self._runs[key] = wandb.init(
                project=self.project, dir=str(self.folder), group=experiment,
                name=f"{experiment}/run-{int(run)}", job_type="evorobo",
                config={"experiment": experiment, "run": int(run)}, settings=settings,
                reinit="create_new", mode="offline")
        return r

    def write(self, experiment: str, run: int, step: int, values: dict[str, float]) -> None:
        self._run(experiment, run).log(dict(values), step=int(step))

    def end(self, experiment: str, run: int) -> None:
        r = self._runs.pop((experiment, int(run)), None)
        if r is not None:
            r.finish()

    def close(self) -> None:
        # W&B's service process ends with this process (wandb's own exit hook); it is not torn
        # down here, where it may serve W&B runs of the caller's own
        for key in list(self._runs):
            self.end(*key)
