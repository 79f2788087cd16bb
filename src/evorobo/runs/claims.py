"""A command's claims on an experiment's runs: who holds them, their lease and the heartbeat
that renews it.

Runs are claimed one at a time (`Store.claim`) with a lease of `lease_s` seconds, so several
commands can share one database. A heartbeat thread renews the lease from its own connection,
even while segments compute; a claim is free again when its lease expires or its holder
process on this host has died (`evorobo.runs.holders`). What a claim looks like in the file
(the `runs` table's `claimed_by`, `lease_until`, `heartbeat`) is the store's
(`evorobo.runs.store_runs.StoreRuns`).
"""

from __future__ import annotations

import threading
from pathlib import Path

from evorobo.runs.holders import holder_id
from evorobo.runs.store import Store


class Heartbeat(threading.Thread):
    """Renews this command's leases from its own connection, even while segments compute."""

    def __init__(self, db: Path, exp_id: int, holder: str, lease_s: float):
        super().__init__(daemon=True, name="evorobo-heartbeat")
        self.db, self.exp_id, self.holder, self.lease_s = db, exp_id, holder, lease_s
        self.stop = threading.Event()

    def run(self) -> None:
        store = Store(self.db)
        try:
            while not self.stop.wait(self.lease_s / 4):
                try:
                    store.renew(self.exp_id, self.holder, self.lease_s)
                except Exception:  # a busy database: try again next beat
                    pass
        finally:
            store.close()


class Claims:
    """This command's claims in `store` (the database at `db`): one holder id for the whole
    command, leases of `lease_s` seconds, renewed by a `Heartbeat` once `start`ed."""

    def __init__(self, store: Store, db: Path, lease_s: float):
        self.store, self.db, self.lease_s = store, Path(db), lease_s
        self.holder = holder_id()
        self.heartbeat: Heartbeat | None = None

    def start(self, exp_id: int) -> None:
        """Start renewing this command's leases on the runs of experiment `exp_id`."""
        self.heartbeat = Heartbeat(self.db, exp_id, self.holder, self.lease_s)
        self.heartbeat.start()

    def take(self, exp_id: int, below: int) -> int | None:
        """Claim one unfinished run (index < `below`) that nobody holds: its index, or None."""
        return self.store.claim(exp_id, self.holder, self.lease_s, below)

    def stop(self) -> None:
        """Stop the heartbeat; its connection is closed when this returns."""
        if self.heartbeat is None:
            return
        self.heartbeat.stop.set()
        try:
            self.heartbeat.join()
        except RuntimeError:  # Ctrl-C inside start(): it stops at once when it runs
            pass

    def release(self, exp_id: int) -> None:
        """Give back every unfinished claim of this command (they stay resumable)."""
        self.store.release(exp_id, self.holder)
