"""Test functions for the strategies' examples (docs/strategies.md): Rosenbrock for CMA-ES, a
function with descriptors for MAP-Elites, ZDT1 (two objectives) for NSGA-II.

    evorobo run examples/cmaes-rosenbrock.toml
    evorobo run examples/map-elites-arm.toml
    evorobo run examples/nsga2-zdt1.toml
    python examples/benchmarks.py            # the three from Python, then a report
"""

import numpy as np

import evorobo


def rosenbrock_f(x):
    return float(np.sum(100.0 * (x[1:] - x[:-1] ** 2) ** 2 + (1.0 - x[:-1]) ** 2))


def arm_f(angles):
    """A planar arm of 6 unit-length joints (angles in [-pi, pi]): the descriptors are where its
    hand ends up (x, y in [-6, 6]); the score is how smooth it is (minus the variance of the
    angles: MAP-Elites' classic "arm" task)."""
    a = np.cumsum(angles)
    return {"fitness": -float(np.var(angles)), "x": float(np.sum(np.cos(a))),
            "y": float(np.sum(np.sin(a)))}


def zdt1_f(x):
    """ZDT1 (Zitzler, Deb & Thiele 2000): minimise f1 = x0 and f2 = g (1 - sqrt(f1 / g))."""
    g = 1.0 + 9.0 * float(np.mean(x[1:]))
    return {"fitness": float(x[0]), "f2": g * (1.0 - np.sqrt(x[0] / g))}


rosenbrock = evorobo.function_task(rosenbrock_f, genome="vector", maximize=False, length=10,
                                   low=-5.0, high=5.0, success=lambda f: f < 1e-8)
arm = evorobo.function_task(arm_f, genome="vector", maximize=True, length=6, low=-np.pi,
                            high=np.pi)
zdt1 = evorobo.function_task(zdt1_f, genome="vector", maximize=False, length=10, low=0.0,
                             high=1.0)

if __name__ == "__main__":
    from pathlib import Path

    here = Path(__file__).resolve().parent
    db = Path("results/strategies.db")
    for name in ("cmaes-rosenbrock", "map-elites-arm", "nsga2-zdt1"):
        config = evorobo.load_config(here / f"{name}.toml")
        evorobo.run_experiment(config, db)
    evorobo.build_report(db, Path("report-strategies"))
