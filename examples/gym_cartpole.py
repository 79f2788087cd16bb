"""A Gymnasium environment evaluated outside evorobo, through ask/tell: CartPole-v1 and a linear
policy (push right when w . observation + b > 0), evolved by evorobo's loop, stored in its
results store (checkpoints, resume, status, report) like any other experiment.

    python examples/gym_cartpole.py [--db results/cartpole.db] [--out report-cartpole]
                                    [--set section.key=value ...]

Run it again and it resumes: finished runs are kept, an interrupted run goes on from its last
checkpoint with the very genomes it would have been asked for. Each generation scores every
policy on the same episodes, their seeds drawn from the generation's seed (`batch.seed`), so
the scores, and so the whole run, are reproducible.
"""

import argparse
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import evorobo

EPISODES = 2  # per policy and generation


def episode_return(env, w, seed: int) -> float:
    obs, _ = env.reset(seed=seed)
    total = 0.0
    while True:
        obs, reward, terminated, truncated, _ = env.step(int(obs @ w[:4] + w[4] > 0))
        total += reward
        if terminated or truncated:
            return total


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--db", type=Path, default=Path("results/cartpole.db"))
    ap.add_argument("--out", type=Path, default=Path("report-cartpole"))
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    args = ap.parse_args(argv)
    config = evorobo.load_config(Path(__file__).with_name("gym_cartpole.toml"), args.set)
    env = gym.make("CartPole-v1")
    with evorobo.AskTell(config, args.db) as experiment:
        for run in experiment.runs():  # each unfinished run (resumed where it stopped)
            while not run.finished:
                batch = run.ask()  # the genomes that need a score: 5-vectors here
                seeds = np.random.default_rng(batch.seed).integers(0, 2**31, EPISODES)
                run.tell([np.mean([episode_return(env, w, int(s)) for s in seeds])
                          for w in batch.genomes])
            print(f"run {run.index}: best return {run.best_fitness:g} after "
                  f"{run.generation + 1} generations", file=sys.stderr)
    evorobo.build_report(args.db, args.out, quiet=True)
    print(f"report in {args.out}/index.html", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
