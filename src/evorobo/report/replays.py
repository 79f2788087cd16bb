"""Replays in the report: each task owns its own (the task protocol's optional `replay`, and
`PLAYER`, the JavaScript that draws it); the report only finds them by `task.kind`.

`replay_for(config, genome)` returns the task's JSON-able trace `{"kind": ..., ...}` or None for
a task without a replay; `players_js(kinds)` is the players of the tasks named, as one script
(static/players.js). A task that cannot be loaded has no replay (the page says so).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Iterable


def _task(kind):
    from evorobo.tasks.registry import load_task

    return load_task(kind)


def replay_for(config: dict, genome: Any) -> dict | None:
    """The task's replay of `genome` under `config`: the task's `replay(task, genome_config,
    genome, seed)` called with its typed config, the `[genome]` table and the experiment's seed
    (0 when the config names none: a hand-built robot's)."""
    mod = _task(config.get("task", {}).get("kind"))
    fn = getattr(mod, "replay", None)
    if fn is None:
        return None
    from evorobo.config import section

    task = section(mod.TaskConfig, config["task"], "task", skip=("kind",))
    seed = int((config.get("experiment") or {}).get("seed", 0))
    return fn(task, dict(config["genome"]), genome, seed)


def players_js(kinds: Iterable[object]) -> str:
    """The players (`PLAYER` files) of the tasks in `kinds`, joined; tasks that fail to load or
    have no player are left out (their replays say "no player for this replay")."""
    parts, seen = [], set()
    for kind in sorted({str(k) for k in kinds}):
        try:
            path = getattr(_task(kind), "PLAYER", None)
        except Exception:
            continue
        if path is None or Path(path) in seen:
            continue
        seen.add(Path(path))
        parts.append(f"// player of task {kind}: {Path(path).name}\n"
                     + Path(path).read_text(encoding="utf-8"))
    return "\n".join(parts) if parts else "// no task with a player in this report\n"
