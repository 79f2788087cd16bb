"""TensorBoard: event files written with TensorBoard's own writer (`tensorboard.summary.Writer`;
no TensorFlow, no PyTorch), one folder per run: `DIR/EXPERIMENT/run-INDEX`, a scalar per
number (the tag is its name, the step the generation). `tensorboard --logdir DIR` shows them,
the experiments and runs as TensorBoard's runs."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from evorobo.loggers.base import Logger, require, safe_name


class TensorBoardLogger(Logger):
    """Writes each generation's scalars to TensorBoard event files under `logdir`."""

    tracker = "tensorboard"

    def __init__(self, logdir: str | os.PathLike[str]) -> None:
        require("tensorboard")
        self.logdir = Path(logdir).resolve()
        self._writers: dict[tuple[str, int], Any] = {}

    def folder(self, experiment: str, run: int) -> Path:
        """Where a run's event files go."""
        return self.logdir / safe_name(experiment) / f"run-{int(run)}"

    def write(self, experiment: str, run: int, step: int, values: dict[str, float]) -> None:
        key = (experiment, int(run))
        w = self._writers.get(key)
        if w is None:
            from tensorboard.summary import Writer

            folder = self.folder(experiment, run)
            folder.mkdir(parents=True, exist_ok=True)
            w = self._writers[key] = Writer(str(folder))
        for name, value in values.items():
            w.add_scalar(name, value, step)

    def end(self, experiment: str, run: int) -> None:
        w = self._writers.pop((experiment, int(run)), None)
        if w is not None:
            w.close()

    def close(self) -> None:
        for key in list(self._writers):
            self.end(*key)
