"""How the store writes values: canonical JSON, config hashes, numpy arrays as bytes (never
pickle), NaN as NULL."""

from __future__ import annotations

import hashlib
import io
import json
import math

import numpy as np


def canonical_json(obj: object) -> str:
    """`obj` as JSON with sorted keys and no spaces: the same value always gives the same text
    (hashes compare)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)


def config_hash(config: dict) -> str:
    """Hash of the resolved config without ``experiment.runs``: adding runs never mixes results,
    because a run's stream depends only on (experiment seed, run index). Nor
    ``experiment.eval_workers``: results do not depend on how many processes score them."""
    c = json.loads(canonical_json(config))
    c.get("experiment", {}).pop("runs", None)
    c.get("experiment", {}).pop("eval_workers", None)  # how many processes score: not results
    return hashlib.sha256(canonical_json(c).encode()).hexdigest()


def _first_difference(old: dict, new: dict, prefix: str = "") -> str:
    """Where two configs differ, for the refusal message (experiment.runs is not compared)."""
    for key in sorted(set(old) | set(new)):
        where = f"{prefix}{key}"
        if where in ("experiment.runs", "experiment.eval_workers"):
            continue
        a, b = old.get(key, "(absent)"), new.get(key, "(absent)")
        if isinstance(a, dict) and isinstance(b, dict):
            found = _first_difference(a, b, where + ".")
            if found:
                return found
        elif a != b:
            show = [json.dumps(v)[:60] for v in (a, b)]
            return f"{where}: stored {show[0]}, now {show[1]}"
    return ""


def arrays_to_bytes(arrays: dict[str, np.ndarray], compress: bool = False) -> bytes:
    """Named numpy arrays as `np.savez` bytes (compressed if asked); an object array is refused, so
    nothing is ever pickled."""
    buf = io.BytesIO()
    clean = {}
    for name, a in arrays.items():
        a = np.asarray(a)
        if a.dtype.hasobject:
            raise ValueError(f"checkpoint array {name!r} has dtype object; refusing to pickle it")
        clean[name] = a
    (np.savez_compressed if compress else np.savez)(buf, **clean)
    return buf.getvalue()


def arrays_from_bytes(blob: bytes) -> dict[str, np.ndarray]:
    """The arrays of `arrays_to_bytes` bytes, loaded with pickle disallowed."""
    with np.load(io.BytesIO(blob), allow_pickle=False) as z:
        return {name: z[name] for name in z.files}


def _num(x):
    """A float for SQLite; NaN is stored as NULL."""
    if x is None:
        return None
    x = float(x)
    return None if math.isnan(x) else x
