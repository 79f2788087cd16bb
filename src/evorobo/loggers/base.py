"""The `Logger` protocol and what every adapter shares."""

from __future__ import annotations

import importlib
import os
from collections.abc import Mapping
from types import ModuleType
from typing import TYPE_CHECKING, Any, Self

from evorobo.errors import UserError

if TYPE_CHECKING:
    from evorobo.evolve.callbacks import RunInfo

RECORD_SCALARS = ("best", "mean", "median", "worst", "evaluations")
# tracker name -> (module:class, the library imported, the extra that installs it)
TRACKERS = {
    "tensorboard": ("evorobo.loggers.tensorboard_logger:TensorBoardLogger", "tensorboard",
                    "tensorboard"),
    "mlflow": ("evorobo.loggers.mlflow_logger:MLflowLogger", "mlflow", "mlflow"),
    "wandb": ("evorobo.loggers.wandb_logger:WandbLogger", "wandb", "wandb"),
}


def scalars(record: Mapping[str, Any]) -> dict[str, float]:
    """A stored generation record's numbers, by name: best, mean, median, worst, evaluations,
    then the strategy's metrics (a metric named as one of those is written `strategy/NAME`);
    missing values (NaN, stored as None) are left out."""
    out = {k: float(record[k]) for k in RECORD_SCALARS if record.get(k) is not None}
    for k, v in (record.get("metrics") or {}).items():
        if v is not None:
            out[f"strategy/{k}" if k in RECORD_SCALARS else str(k)] = float(v)
    return out


def require(tracker: str) -> ModuleType:
    """The tracker's library, imported; missing: a one-line UserError naming the extra."""
    _, lib, extra = TRACKERS[tracker]
    try:
        return importlib.import_module(lib)
    except ImportError:
        raise UserError(f"--to {tracker}: the {lib!r} package is not installed (pip install "
                        f"'evorobo[{extra}]')") from None


class Logger:
    """A callback that writes each generation's `scalars` to a tracker, one tracker run per
    (experiment, run index). Adapters implement `write(experiment, run, step, values)`,
    `end(experiment, run)` (the run is finished: close its tracker run) and `close()` (every
    tracker run still open: flushed and closed; writing again opens them again)."""

    tracker = ""

    def __call__(self, record: Mapping[str, Any], run: RunInfo) -> None:
        self.write(str(run.experiment), int(run.run), int(record["generation"]),
                   scalars(record))

    def run_ended(self, run: RunInfo) -> None:
        self.end(str(run.experiment), int(run.run))

    def write(self, experiment: str, run: int, step: int, values: dict[str, float]) -> None:
        raise NotImplementedError

    def end(self, experiment: str, run: int) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_logger(tracker: str, where: str | os.PathLike[str], **options: Any) -> Logger:
    """The logger of a tracker by name ("tensorboard", "mlflow", "wandb") writing to `where`."""
    if tracker not in TRACKERS:
        raise UserError(f"unknown tracker {tracker!r} (one of {', '.join(TRACKERS)})")
    path, _, _ = TRACKERS[tracker]
    module, _, name = path.partition(":")
    require(tracker)
    return getattr(importlib.import_module(module), name)(where, **options)


def safe_name(text: str) -> str:
    """A folder name for an experiment: its name where that is made of letters, digits, '.', '-'
    and '_' only; else those characters kept (others as '_') and 8 hex digits of the name's
    SHA-256, so two names never share a folder."""
    import hashlib

    text = str(text)
    out = "".join(c if (c.isascii() and c.isalnum()) or c in "._-" else "_" for c in text)
    if out == text and not out.startswith("."):
        return out
    return f"{out.strip('.')}-{hashlib.sha256(text.encode()).hexdigest()[:8]}"
