"""What the two GP crossover rules do differently during Koza-settings runs (docs/memory-study.md,
"DEAP's crossover rule in evorobo").

    python tools/gp_crossover_shares.py --rule koza --runs 20 --out results/cx-shares

Runs `--runs` Koza-settings runs on Santa Fe at 600 steps (population 500, 51 generations,
fitness-proportionate selection, crossover 0.9, as `evorobo study baseline --power`), run r with
seed `--seed` + r, under `genome.crossover_points = --rule`. In every generation it reads the
pairs the loop crosses (by wrapping `GPSpace.vary_selected`; the children are the kernel's, the
run is the run it would be without the tool) and computes, exactly from the parents' shapes:

- the chance that Koza's rule picks a parent's root (internal_prob / its internal nodes);
- the chance that DEAP's rule crosses nothing in the pair (a one-node parent, or the drawn kind
  missing below a parent's root, summed over the four kind draws).

Writes OUT/shares.json (per generation of each run) and OUT/shares.md (means over generation
bands) and prints the Markdown; progress on stderr. Bad input: one line, exit 2, nothing written.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

BANDS = ((0, 1), (1, 10), (10, 20), (20, 30), (30, 40), (40, 50))


def pair_shares(arity: np.ndarray, code: np.ndarray, length: np.ndarray, a: np.ndarray,
                b: np.ndarray, internal_prob: float) -> tuple[float, float]:
    """Over the pairs (a[k], b[k]) (rows of `code`): the mean chance that Koza's rule picks a
    parent's root, and the mean chance that DEAP's rule crosses nothing."""
    L = np.asarray(length, np.int64)
    inside = np.arange(code.shape[1])[None, :] < L[:, None]
    internal = (np.asarray(arity)[code] > 0) & inside
    nint = internal.sum(1)
    int_below = nint - internal[:, 0]
    leaf_below = (L - 1) - int_below
    q = float(internal_prob)
    # Koza: the root is internal (a tree of two or more nodes); a leaf root is a one-node tree,
    # picked whatever the kind (the fallback)
    root = np.where(nint > 0, q / np.maximum(nint, 1), 1.0)
    none = np.zeros(len(a))
    for k1, q1 in ((True, q), (False, 1 - q)):
        for k2, q2 in ((True, q), (False, 1 - q)):
            lack1 = (int_below[a] == 0) if k1 else (leaf_below[a] == 0)
            lack2 = (int_below[b] == 0) if k2 else (leaf_below[b] == 0)
            none += q1 * q2 * (lack1 | lack2)
    none = np.where((L[a] < 2) | (L[b] < 2), 1.0, none)
    if not len(a):
        return float("nan"), float("nan")
    return float(np.r_[root[a], root[b]].mean()), float(none.mean())


def config(rule: str, seed: int, population: int, generations: int) -> str:
    return f"""[experiment]
name = "cx-shares-{rule}"
seed = {seed}
runs = 1
[task]
kind = "ant"
trail = "santafe"
steps = 600
[genome]
kind = "gp"
max_depth = 17
max_size = 32000
init_min_depth = 2
init_max_depth = 6
internal_prob = 0.9
crossover_tries = 1
crossover_points = "{rule}"
[evolution]
population = {population}
generations = {generations}
selection = "koza"
crossover = 0.9
mutation = 0.0
reproduction = 0.1
elitism = 0
stop_at_success = true
top_k = 1
"""


def measure(rule: str, runs: int, seed: int, population: int = 500, generations: int = 51,
            progress=None) -> list[dict]:
    """One row per generation of each run: run, generation, root share, nothing share, mean
    size of the parents."""
    from evorobo.cli import main as cli
    from evorobo.genomes import gp_space
    from evorobo.genomes.space import OP_CROSS

    rows: list[dict] = []
    orig = gp_space.GPSpace.vary_selected
    state = {"run": 0, "gen": 0}

    def wrapped(self, pop, idx, ops, rng):
        idx = np.asarray(idx, np.int64)
        ops = np.asarray(ops)
        n = len(idx) // 2 * 2
        pair = (ops[0:n:2] == OP_CROSS) & (ops[1:n:2] == OP_CROSS)
        code, length = pop.code[idx], pop.length[idx]
        root, none = pair_shares(self.arity, code, length, np.arange(0, n, 2)[pair],
                                 np.arange(1, n, 2)[pair], self.cfg.internal_prob)
        rows.append({"run": state["run"], "generation": state["gen"], "koza_root": root,
                     "deap_nothing": none, "mean_size": float(np.mean(length))})
        state["gen"] += 1
        return orig(self, pop, idx, ops, rng)

    gp_space.GPSpace.vary_selected = wrapped
    try:
        with tempfile.TemporaryDirectory() as tmp:
            cfg = Path(tmp) / "cx.toml"
            for r in range(runs):
                state.update(run=r, gen=0)
                cfg.write_text(config(rule, seed + r, population, generations))
                if cli(["run", str(cfg), "--db", str(Path(tmp) / f"r{r}.db"), "--quiet"]) != 0:
                    raise RuntimeError(f"run {r} failed")
                if progress:
                    progress(r + 1, runs)
    finally:
        gp_space.GPSpace.vary_selected = orig
    return rows


def bands(rows: list[dict]) -> list[dict]:
    out = []
    for lo, hi in BANDS:
        sel = [r for r in rows if lo <= r["generation"] < hi]
        if sel:
            out.append({"generations": [lo, hi - 1], "count": len(sel),
                        **{k: float(np.mean([r[k] for r in sel]))
                           for k in ("koza_root", "deap_nothing", "mean_size")}})
    return out


def markdown(rule: str, runs: int, seed: int, table: list[dict]) -> str:
    lines = [f"Runs under `crossover_points = \"{rule}\"` ({runs}, seeds "
             f"{seed}..{seed + runs - 1}), parents of the crossover pairs of each generation:", "",
             "| generations | generations seen | Koza's rule picks a root (a parent) | "
             "DEAP's rule crosses nothing (a pair) | mean size |", "|---|---|---|---|---|"]
    for b in table:
        lo, hi = b["generations"]
        lines.append(f"| {lo}-{hi} | {b['count']} | {b['koza_root']:.3f} | "
                     f"{b['deap_nothing']:.3f} | {b['mean_size']:.0f} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    from evorobo.errors import UserError

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rule", default="koza", help="koza or deap (genome.crossover_points)")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1992)
    ap.add_argument("--population", type=int, default=500)
    ap.add_argument("--generations", type=int, default=51)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    try:
        if args.rule not in ("koza", "deap"):
            raise UserError(f"--rule: koza or deap, got {args.rule!r}")
        if args.runs < 1 or args.population < 2 or args.generations < 2 or args.seed < 0:
            raise UserError("--runs must be >= 1, --population and --generations >= 2, "
                            "--seed >= 0")
        if args.out.exists() and not args.out.is_dir():
            raise UserError(f"--out: {args.out} is a file")
    except UserError as e:
        print(f"gp_crossover_shares: {e}", file=sys.stderr)
        return 2

    def say(done, total):
        print(f"gp_crossover_shares: run {done}/{total}", file=sys.stderr)

    rows = measure(args.rule, args.runs, args.seed, args.population, args.generations, say)
    table = bands(rows)
    md = markdown(args.rule, args.runs, args.seed, table)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "shares.json").write_text(json.dumps(
        {"rule": args.rule, "runs": args.runs, "seed": args.seed, "bands": table,
         "rows": rows}, indent=1))
    (args.out / "shares.md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
