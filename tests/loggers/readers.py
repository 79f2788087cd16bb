"""What the trackers hold, read back with each library's own reader: {(experiment, run):
{name: [(step, value), ...]}}."""

import json
import struct
from pathlib import Path


def tensorboard(logdir) -> dict:
    """TensorBoard's `EventAccumulator` on each run folder (`EXPERIMENT/run-INDEX`)."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    from tensorboard.util import tensor_util

    out = {}
    for folder in sorted(Path(logdir).glob("*/run-*")):
        acc = EventAccumulator(str(folder))
        acc.Reload()
        series = {}
        for tag in acc.Tags()["tensors"]:
            series[tag] = [(e.step, float(tensor_util.make_ndarray(e.tensor_proto)))
                           for e in acc.Tensors(tag)]
        out[(folder.parent.name, int(folder.name.split("-")[1]))] = series
    return out


def mlflow(folder) -> dict:
    """`MlflowClient.get_metric_history` of every run of every experiment of the file store."""
    import os

    os.environ.setdefault("MLFLOW_ALLOW_FILE_STORE", "true")
    from mlflow.tracking import MlflowClient

    client = MlflowClient(tracking_uri="file:" + str(Path(folder).resolve()))
    out = {}
    for exp in client.search_experiments():
        for run in client.search_runs([exp.experiment_id]):
            key = (run.data.tags["evorobo.experiment"], int(run.data.tags["evorobo.run"]))
            assert exp.name == key[0] and run.info.run_name == f"run-{key[1]}"
            out[key] = {name: sorted((m.step, m.value)
                                     for m in client.get_metric_history(run.info.run_id, name))
                        for name in run.data.metrics}
    return out


BLOCK = 32768  # the LevelDB log format of W&B's transaction log (run-ID.wandb)


def _wandb_records(path: Path):
    """The raw records of a .wandb file: a 7-byte header (":W&B", magic, version), then LevelDB
    log blocks of records (checksum, length, type: full, first, middle, last)."""
    data = path.read_bytes()
    assert data[:4] == b":W&B"
    pos, part = 7, b""
    while pos + 7 <= len(data):
        left = BLOCK - pos % BLOCK
        if left < 7:
            pos += left
            continue
        _, n, kind = struct.unpack("<IHB", data[pos:pos + 7])
        if kind == 0 and n == 0:  # the rest of the block is padding
            pos += left
            continue
        chunk, pos = data[pos + 7:pos + 7 + n], pos + 7 + n
        if kind == 1:
            yield chunk
        elif kind == 2:
            part = chunk
        elif kind == 3:
            part += chunk
        elif kind == 4:
            yield part + chunk


def wandb(folder) -> dict:
    """Each offline run's history, its records decoded by wandb's own protobuf (`Record`) (wandb
    0.32 has no Python reader of its files left, so the log framing is read here)."""
    from wandb.proto import wandb_internal_pb2

    out = {}
    for path in sorted(Path(folder).glob("wandb/offline-run-*/run-*.wandb")):
        name, series = None, {}
        for raw in _wandb_records(path):
            rec = wandb_internal_pb2.Record()
            rec.ParseFromString(raw)
            kind = rec.WhichOneof("record_type")
            if kind == "run":
                name = rec.run.display_name
                assert rec.run.run_group == name.rsplit("/run-", 1)[0]
            elif kind == "history":
                items = {i.key or "/".join(i.nested_key): json.loads(i.value_json)
                         for i in rec.history.item}
                for k, v in items.items():
                    if not k.startswith("_"):
                        series.setdefault(k, []).append((int(rec.history.step.num), float(v)))
        experiment, _, run = name.rpartition("/run-")
        out[(experiment, int(run))] = series
    return out
