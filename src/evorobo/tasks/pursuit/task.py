"""The symmetry study's task: `[task] kind = "pursuit"` (Yasuda et al.; docs/pursuit-model.md).

An individual is a typed GP decision tree (the intelligence gene) plus the 6-real morphology gene
(alpha, beta, gamma of each sensor, degrees). Both are varied together by `PursuitSpace`: a
crossover pair crosses its trees (subtree crossover) and its morphologies (BLX-alpha); a mutated
individual has its tree mutated (subtree mutation) or, with probability `morph_share`, its
morphology (Gaussian, sigma relative to each gene's range). Fitness is Eq. 1 averaged over
`trials` trials (minimised); every generation draws fresh trials from the loop's seed.

Search readings (docs/symmetry-study.md, "Model or search"; `[genome]` keys, recorded only when they
differ from the default, so older configs keep their hashes): `mutation_unit = "node"` reads the
chapter's mutation ratio per node and gene instead of per offspring: every offspring (copied or
crossed, as the loop's operators made it) then has each tree node point-mutated (replaced by a
primitive of the same signature: L <-> R, AND <-> OR, an action by another) and each morphology gene
mutated with probability `node_rate`; the study sets the loop's own mutation share to 0 for it.
`morph_mutation = "uniform"`: a morphology mutation redraws one gene, chosen at random, uniformly
over its range (instead of the Gaussian step of every gene).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from evorobo.config import param, section
from evorobo.errors import UserError
from evorobo.evolve.problem import Evaluation, Problem
from evorobo.genomes.gp_space import GPConfig, GPSpace
from evorobo.genomes.space import OP_MUTATE, SpaceBase
from evorobo.genomes.vector_space import VecPop, VectorSpace
from evorobo.tasks.pursuit.model import (
    CASES,
    DETECTS,
    DT_MIN,
    INTEGRATORS,
    MORPH_HIGH,
    MORPH_LOW,
    MORPH_NAMES,
    SENSOR_AXES,
    STOPS,
    T_MAX_LIMIT,
    TARGETS,
    TURNS,
    Arena,
    check_combination,
    check_dt,
)


@dataclass(frozen=True)
class TaskConfig:
    """`[task]` keys of the pursuit arena: the case, trials, step and integrator, the G-P noise and
    the model's readings."""
    case: str = param("A", choices=tuple(CASES), help="A: robot 0.2, target 0.1 m/s; B: reverse")
    trials: int = param(2, min=1, max=1000, help="N trials per evaluation (not given: 2)")
    dt: float = param(0.05, min=DT_MIN, max=0.1,
                      help="exact: sub-interval while the bodies touch; rk4: step (s, divides "
                           "0.1; chosen by the accuracy study)")
    integrator: str = param("exact", choices=INTEGRATORS,
                            help="exact: closed-form flow between samples; rk4: classic RK4")
    sensor_axis: str = param("radial", choices=SENSOR_AXES,
                             help="radial: visual axis at alpha + gamma; heading: at gamma")
    target: str = param("two-wheeled", choices=TARGETS,
                        help="two-wheeled: Eq. 2 body, random actions; heading-walk: old")
    target_hold: int = param(5, min=1, max=100000,
                             help="sensor samples each random target action is held")
    gp_noise: float = param(0.0, min=0.0, max=1.0,
                            help="G-P noise ratio: share of developments that are disturbed")
    gp_noise_mode: str = param("share", choices=("share", "scale"),
                               help="share: the ratio is the probability that a development is "
                                    "disturbed; scale: every one is, with sd ratio * gp_noise_sd",
                               omit_default=True)
    gp_noise_sd: float = param(1.0 / 3.0, min=0.0, max=90.0,
                               help="G-P disturbance sd, deg (normal, clipped to gp_noise_clip)",
                               omit_default=True)
    gp_noise_clip: float = param(1.0, min=0.0, max=90.0,
                                 help="G-P disturbance clipped to +- this, deg (source: 1)",
                                 omit_default=True)
    # The motor readings (docs/pursuit-model.md; Fig. 4 is missing from the text): the robot's
    # actions only, the random target keeps the defaults. Omitted from resolved configs at their
    # defaults.
    turn: str = param("spin", choices=TURNS,
                      help="the robot's TURN_L/R: spin in place (wheels opposite), pivot about "
                           "the inner wheel (outer wheel only) or arc (inner wheel at arc_inner "
                           "of the outer)", omit_default=True)
    backward_speed: float = param(1.0, min=0.0, max=1.0,
                                  help="MOVE_B's speed as a fraction of MOVE_F's",
                                  omit_default=True)
    stop: str = param("coast", choices=STOPS,
                      help="the robot's STOP: coast (zero torque, friction stops it) or brake "
                           "(stops at once)", omit_default=True)
    # The sensor and target readings never tried before (docs/pursuit-model.md), omitted from
    # resolved configs at their defaults.
    arc_inner: float = param(0.5, min=0.0, max=1.0, max_open=True,
                             help="turn arc: the inner wheel's torque as a fraction of the "
                                  "outer's", omit_default=True)
    target_drive: float = param(0.0, min=0.0, max=1.0,
                                help="the two-wheeled target's centre speed while it turns, a "
                                     "fraction of its top speed (0: spins in place; 1: drives "
                                     "on at full speed, same turn rate)", omit_default=True)
    sensor_detect: str = param("centre", choices=DETECTS,
                               help="a sensor is ON for the target's centre in its wedge, or "
                                    "(disc) when the target's disc overlaps the wedge",
                               omit_default=True)
    sensor_range: float | None = param(None, min=0.0, min_open=True,
                                       help="m: a sensor sees nothing beyond it (the centre's, "
                                            "or the disc's nearest point's distance); none: "
                                            "unbounded", omit_default=True)
    sensor_clip_deg: float = param(3.0, min=0.0, max=90.0,
                                   help="the recognition error is clipped to +- this, deg "
                                        "(source: 3)", omit_default=True)
    t_min: float = param(20.0, min=0.1, max=T_MAX_LIMIT,
                         help="each trial's T is uniform in [t_min, t_max] s")
    t_max: float = param(90.0, min=0.1, max=T_MAX_LIMIT)
    distance: float = param(0.5, min=0.01, help="D, m")
    side: float = param(4.0, min=0.5, help="H, m")
    sensor_sd_deg: float = param(1.0, min=0.0, max=90.0,
                                 help="recognition error sd, deg (clipped to sensor_clip_deg)")
    target_turn_sd: float = param(0.3, min=0.0, help="target heading step per sample, rad")
    tau: float = param(0.1, min=0.001, help="speed time constant M / c_v, s")
    init_half: float = param(0.5, min=0.0, help="half side of the centre start region, m")

    def validate(self) -> None:
        if self.t_min > self.t_max:
            raise UserError(f"task.t_max: must be >= task.t_min ({self.t_min}), found "
                            f"{self.t_max}")
        check_dt(self.dt, 0.1, "task.dt")
        check_combination(self.turn, self.arc_inner, self.target, self.target_drive,
                          lambda name: f"task.{name}")
        if self.init_half > self.side / 2 - 0.06:
            raise UserError("task.init_half: the start region must lie inside the arena")

    def arena(self) -> Arena:
        return Arena(self.case, dt=self.dt, t_min=self.t_min, t_max=self.t_max,
                     distance=self.distance, side=self.side, sensor_sd_deg=self.sensor_sd_deg,
                     target_turn_sd=self.target_turn_sd, tau=self.tau, init_half=self.init_half,
                     integrator=self.integrator, sensor_axis=self.sensor_axis,
                     target=self.target, target_hold=self.target_hold, turn=self.turn,
                     backward_speed=self.backward_speed, stop=self.stop,
                     arc_inner=self.arc_inner, target_drive=self.target_drive,
                     sensor_detect=self.sensor_detect, sensor_range=self.sensor_range,
                     sensor_clip_deg=self.sensor_clip_deg)


MUTATION_UNITS = ("offspring", "node")
MORPH_MUTATIONS = ("gaussian", "uniform")


@dataclass(frozen=True)
class PursuitGenome:
    """`[genome] kind = "pursuit"`: tree limits (the source gives none) and morphology variation."""

    max_depth: int = param(8, min=1, max=17)
    max_size: int = param(120, min=4, max=2000)
    init_min_depth: int = param(1, min=0, max=17)
    init_max_depth: int = param(4, min=0, max=17)
    internal_prob: float = param(0.9, min=0.0, max=1.0)
    mutation_depth: int = param(3, min=0, max=17)
    morph_sigma: float = param(0.1, min=0.0, min_open=True,
                               help="Gaussian mutation sd relative to each gene's range")
    morph_share: float = param(0.5, min=0.0, max=1.0,
                               help="share of mutations that change the morphology")
    blend_alpha: float = param(0.5, min=0.0)
    # the search readings (docs/symmetry-study.md), omitted from resolved configs at their defaults
    mutation_unit: str = param("offspring", choices=MUTATION_UNITS,
                               help="offspring: the loop's mutation share mutates an offspring "
                                    "once; node: every offspring's nodes and genes are each "
                                    "mutated with probability node_rate", omit_default=True)
    node_rate: float = param(0.1, min=0.0, max=1.0,
                             help="mutation_unit node: the probability per tree node and per "
                                  "morphology gene", omit_default=True)
    morph_mutation: str = param("gaussian", choices=MORPH_MUTATIONS,
                                help="gaussian: every gene takes a normal step of sd "
                                     "morph_sigma; uniform: one gene is redrawn over its range",
                                omit_default=True)
    # the seeded test (docs/symmetry-study.md, "The seeded test"), omitted at its defaults:
    # generation 0 holds `seed_share` of `seed_tree` on morphologies drawn from `seed_morphs`
    seed_tree: str = param("", help="a tree whose copies seed generation 0 (empty: none)",
                           omit_default=True)
    seed_morphs: tuple[tuple[float, ...], ...] = param(
        (), help="the morphologies (6 angles, degrees) the seeded copies draw from",
        omit_default=True)
    seed_share: float = param(0.1, min=0.0, max=1.0, min_open=True,
                              help="the share of generation 0 seeded, in (0, 1]",
                              omit_default=True)

    def gp(self) -> GPConfig:
        return GPConfig(max_depth=self.max_depth, max_size=self.max_size,
                        init_min_depth=self.init_min_depth, init_max_depth=self.init_max_depth,
                        internal_prob=self.internal_prob, mutation_depth=self.mutation_depth)

    def validate(self) -> None:
        self.gp().validate()
        if self.seed_tree:
            from evorobo.tasks.pursuit.genome import parse_tree
            from evorobo.tasks.pursuit.model import check_morph

            try:
                parse_tree(self.seed_tree)
            except UserError as exc:
                raise UserError(f"genome.seed_tree: {exc}") from None
            if not self.seed_morphs:
                raise UserError("genome.seed_morphs: a seeded tree needs at least one "
                                "morphology")
            for i, m in enumerate(self.seed_morphs):
                try:
                    check_morph(list(m))
                except UserError as exc:
                    raise UserError(f"genome.seed_morphs[{i}]: {exc}") from None
        elif self.seed_morphs:
            raise UserError("genome.seed_morphs: given without genome.seed_tree")


GENOME_KINDS = {"pursuit": PursuitGenome}
MAXIMIZE = False
FITNESS_LABEL = "distance-keeping error (Eq. 1, mean over trials)"
PLAYER = Path(__file__).with_name("player.js")  # draws what `replay` returns


def replay(task: TaskConfig, genome_config: dict, genome: Any, seed: int) -> dict:
    """A stored genome replayed for the report's player:
    one fresh trial of a robot and its target."""
    from evorobo.tasks.pursuit.replay import replay as run

    return run(task, genome, seed)


@dataclass
class PursuitPop:
    """A population of pursuit genomes: a decision tree and a six-angle morphology each."""
    tree: object  # GPPop
    morph: VecPop

    def __len__(self) -> int:
        return len(self.morph)


class PursuitSpace(SpaceBase):
    """Tree and morphology varied together (see the module docstring)."""

    def __init__(self, cfg: PursuitGenome | None = None):
        from evorobo.tasks.pursuit.genome import PSET

        cfg = cfg or PursuitGenome()
        self.cfg = cfg
        self.trees = GPSpace(PSET, cfg.gp())
        self.morphs = VectorSpace(MORPH_LOW, MORPH_HIGH, sigma=cfg.morph_sigma, gene_rate=1.0,
                                  crossover="blend", alpha=cfg.blend_alpha, names=MORPH_NAMES)

    def init_population(self, n: int, rng: np.random.Generator) -> PursuitPop:
        pop = PursuitPop(self.trees.init_population(n, rng), self.morphs.init_population(n, rng))
        return self._seeded(pop, n, rng) if self.cfg.seed_tree else pop

    def _seeded(self, pop, n, rng):
        """The first round(seed_share x n) individuals (at least one) replaced by copies of the
        seed tree, each on a morphology drawn from seed_morphs (without replacement while the
        pool lasts); drawn after the population, so the rest is the unseeded generation 0."""
        k = min(n, max(1, round(self.cfg.seed_share * n)))
        pool = np.asarray(self.cfg.seed_morphs, dtype=float).reshape(-1, 6)
        pick = rng.choice(len(pool), size=k, replace=k > len(pool))
        one = self.trees.from_json({"tree": self.cfg.seed_tree})
        trees = self.trees.concat([self.trees.take(one, np.zeros(k, np.int64)),
                                   self.trees.take(pop.tree, np.arange(k, n))])
        x = pop.morph.x.copy()
        x[:k] = pool[pick]
        return PursuitPop(trees, VecPop(x))

    def vary_ops(self, parents: PursuitPop, ops: np.ndarray,
                 rng: np.random.Generator) -> PursuitPop:
        ops = np.asarray(ops, np.int8)
        mut = ops == OP_MUTATE
        to_morph = mut & (rng.random(len(ops)) < self.cfg.morph_share)
        tree_ops = np.where(to_morph, 0, ops).astype(np.int8)
        morph_ops = np.where(mut & ~to_morph, 0, ops).astype(np.int8)
        uniform = self.cfg.morph_mutation == "uniform"
        if uniform:  # the Gaussian step is replaced by a redraw below
            redraw = morph_ops == OP_MUTATE
            morph_ops = np.where(redraw, 0, morph_ops).astype(np.int8)
        kids = PursuitPop(self.trees.vary_ops(parents.tree, tree_ops, rng),
                          self.morphs.vary_ops(parents.morph, morph_ops, rng))
        if uniform:
            self._redraw_one_gene(kids.morph.x, np.flatnonzero(redraw), rng)
        if self.cfg.mutation_unit == "node":
            kids = self._mutate_per_node(kids, rng)
        return kids

    def _redraw_one_gene(self, x, rows, rng) -> None:
        genes = rng.integers(0, x.shape[1], size=len(rows))
        x[rows, genes] = MORPH_LOW[genes] + rng.random(len(rows)) * (MORPH_HIGH - MORPH_LOW)[genes]

    def _mutate_per_node(self, kids, rng):
        """Every node of every tree is point-mutated, and every morphology gene mutated, with
        probability node_rate (the per-node reading of the mutation ratio)."""
        from evorobo.genomes.gp_space import GPPop

        rate = self.cfg.node_rate
        tree = kids.tree
        code = tree.code.copy()
        inside = np.arange(code.shape[1])[None, :] < tree.length[:, None]
        alt, n_alt = self.trees.alt, self.trees.n_alt
        hit = inside & (rng.random(code.shape) < rate)
        hit &= n_alt[code] > 0
        old = code[hit].astype(np.int64)
        pick = (rng.random(len(old)) * n_alt[old]).astype(np.int64)
        code[hit] = alt[old, pick]
        x = kids.morph.x.copy()
        genes = rng.random(x.shape) < rate
        if self.cfg.morph_mutation == "uniform":
            new = MORPH_LOW + rng.random(x.shape) * (MORPH_HIGH - MORPH_LOW)
        else:
            new = x + rng.normal(0.0, 1.0, x.shape) * self.cfg.morph_sigma * (MORPH_HIGH
                                                                             - MORPH_LOW)
        x = np.clip(np.where(genes, new, x), MORPH_LOW, MORPH_HIGH)
        return PursuitPop(GPPop(code, tree.length.copy()), VecPop(x))

    def take(self, pop: PursuitPop, idx: np.ndarray) -> PursuitPop:
        return PursuitPop(self.trees.take(pop.tree, idx), self.morphs.take(pop.morph, idx))

    def size(self, pop: PursuitPop) -> int:
        return len(pop.morph)

    def sizes(self, pop: PursuitPop) -> np.ndarray:
        return self.trees.sizes(pop.tree)

    def to_json(self, pop: PursuitPop, i: int) -> dict[str, Any]:
        return {"tree": self.trees.to_text(pop.tree, i),
                "morph": [round(float(v), 9) for v in pop.morph.x[i]]}

    def from_json(self, obj: Any) -> PursuitPop:
        from evorobo.tasks.pursuit.model import check_morph

        if not isinstance(obj, dict) or "tree" not in obj or "morph" not in obj:
            raise UserError('a pursuit genome must be {"tree": "...", "morph": [6 numbers]}')
        morph = check_morph(obj["morph"])
        return PursuitPop(self.trees.from_json({"tree": obj["tree"]}), VecPop(morph[None]))

    def to_text(self, pop: PursuitPop, i: int) -> str:
        return f"{self.trees.to_text(pop.tree, i)} | {self.morphs.to_text(pop.morph, i)}"

    def to_arrays(self, pop: PursuitPop) -> dict[str, np.ndarray]:
        out = {f"tree.{k}": v for k, v in self.trees.to_arrays(pop.tree).items()}
        out.update({f"morph.{k}": v for k, v in self.morphs.to_arrays(pop.morph).items()})
        return out

    def from_arrays(self, arrays: dict[str, np.ndarray]) -> PursuitPop:
        def part(prefix):
            return {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}

        return PursuitPop(self.trees.from_arrays(part("tree.")),
                          self.morphs.from_arrays(part("morph.")))

    def concat(self, pops: list[PursuitPop]) -> PursuitPop:
        return PursuitPop(self.trees.concat([p.tree for p in pops]),
                          self.morphs.concat([p.morph for p in pops]))

    def tables(self, pop: PursuitPop) -> np.ndarray:
        from evorobo.tasks.pursuit.genome import compile_tables

        return compile_tables(pop.tree.code, pop.tree.length.astype(np.int64))


def build(task: TaskConfig, genome: dict) -> Problem:
    """The pursuit task's `Problem`: Eq. 1's fitness (minimised) over N trials, the trials and
    noise keyed by the evaluation seed and each individual's place in the generation."""
    from evorobo.tasks.pursuit import sim

    cfg = section(PursuitGenome, genome, "genome", skip=("kind",))
    space = PursuitSpace(cfg)
    arena = task.arena()

    def evaluate(pop, generation, rng_seed, index=None):
        tables = space.tables(pop)
        n = len(tables)
        # Noise (G-P disturbance, trials) is keyed by each robot's position in the generation's
        # batch, so a batch scored in chunks (split "index") gets the same trials.
        keys = np.arange(n) if index is None else np.asarray(index, np.int64)
        fit, _, dist = sim.evaluate(tables, pop.morph.x, arena, int(rng_seed) % 2**64,
                                    task.trials, keys=keys, gp_ratio=task.gp_noise,
                                    gp_sd=task.gp_noise_sd, gp_clip=task.gp_noise_clip,
                                    gp_mode=task.gp_noise_mode)
        return Evaluation(fit, np.zeros(n, bool), {"mean_distance": dist.mean(axis=1)})

    return Problem(space=space, evaluate=evaluate, maximize=False,
                   name=f"pursuit-{task.case}-noise{task.gp_noise:g}", split="index",
                   measures=sensor_measures(task.sensor_axis))


def sensor_measures(sensor_axis: str = "radial") -> dict:
    """The sensor arrangement as numbers a strategy may ask for by name (MAP-Elites'
    descriptors), from the morphology alone, in degrees: `axis_L`, `axis_R` (each sensor's
    visual axis from the heading, R's mirrored: a symmetric robot has axis_L = axis_R; radial
    axes at alpha + gamma, heading axes at gamma) and the structural indices `alpha_asym`,
    `beta_asym`, `gamma_asym` (|aL - aR|, |bL - bR|, |gL - gR|)."""
    from evorobo.evolve.problem import Measure

    radial = sensor_axis == "radial"
    lo, hi = (-90.0, 180.0) if radial else (-90.0, 90.0)

    def axis(k):
        return lambda pop: pop.morph.x[:, 3 * k + 2] + (pop.morph.x[:, 3 * k] if radial else 0)

    def asym(j):
        return lambda pop: np.abs(pop.morph.x[:, j] - pop.morph.x[:, j + 3])

    span = MORPH_HIGH[:3] - MORPH_LOW[:3]
    return {
        "axis_L": Measure(axis(0), lo, hi, "sensor L's visual axis, deg left of the heading"),
        "axis_R": Measure(axis(1), lo, hi, "sensor R's visual axis, deg right of the heading"),
        **{f"{n}_asym": Measure(asym(j), 0.0, float(span[j]), f"|{n}_L - {n}_R|, deg")
           for j, n in enumerate(("alpha", "beta", "gamma"))},
    }
