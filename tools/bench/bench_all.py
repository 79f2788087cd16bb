"""Run every `evorobo bench` and collect their JSON into one file (used by `make bench`).

    .venv/bin/python tools/bench/bench_all.py [--out results/bench.json] [WHAT ...]
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import platform
import subprocess
import sys
import time
from pathlib import Path

ALL = ["ant", "run", "pursuit", "modular", "parallel", "strategies"]
# Arguments beyond --json: the run benchmark is measured on both cores of the project's machine
# (evorobo's shared default is --workers 1).
EXTRA = {"run": ["--workers", "2"]}
# Recorded with the results (the README says which versions its figures were measured with).
LIBRARIES = ("numpy", "numba", "llvmlite", "scipy", "pandas", "mujoco", "deap", "cma", "ribs",
             "dask", "distributed")


def environment() -> dict:
    """Python, the platform and the versions of the libraries the benchmarks exercise."""
    def version(name: str) -> str | None:
        try:
            return importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            return None

    return {"python": platform.python_version(), "platform": platform.platform(),
            "evorobo": version("evorobo"), **{lib: version(lib) for lib in LIBRARIES}}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", nargs="*", help=f"some of {', '.join(ALL)} (default: all)")
    ap.add_argument("--out", type=Path, default=Path("results/bench.json"))
    args = ap.parse_args()
    unknown = sorted(set(args.what) - set(ALL))
    if unknown:
        ap.error(f"unknown benchmark {unknown[0]!r} (choose from {', '.join(ALL)})")
    results: dict = {"environment": environment()}
    failed = []
    for what in args.what or ALL:
        t0 = time.perf_counter()
        r = subprocess.run(
            [sys.executable, "-m", "evorobo", "bench", what, "--json", *EXTRA.get(what, [])],
            capture_output=True, text=True,
        )
        if r.returncode != 0:
            failed.append(what)
            print(f"bench {what}: failed\n{r.stderr}", file=sys.stderr)
            continue
        results[what] = json.loads(r.stdout)
        results[what]["bench_wall_s"] = round(time.perf_counter() - t0, 2)
        print(f"bench {what}: done in {results[what]['bench_wall_s']} s", file=sys.stderr)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2) + "\n")
    print(json.dumps(results, indent=2))
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
