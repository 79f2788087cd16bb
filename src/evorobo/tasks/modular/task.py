"""`[task] kind = "modular"`: cube-module robots on a plane or stairs, in MuJoCo.

Genomes: `[genome] kind = "messy"` (the Messy GA of `evorobo.genomes.messy`, decoded by
`encode_messy`) or `kind = "gp"` (typed trees over `encode_gp.MODULAR_PSET`, varied by
`evorobo.genomes.gp_space.GPSpace`). Both grow the body through the same lattice builder.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from evorobo.config import param, section
from evorobo.errors import UserError
from evorobo.genomes.gp_space import GPConfig
from evorobo.tasks.modular import encode_gp, encode_messy
from evorobo.tasks.modular.body import ModuleSpec
from evorobo.tasks.modular.mjcf import Stairs
from evorobo.tasks.modular.robust import RobustSet
from evorobo.tasks.modular.sim import Episode

if TYPE_CHECKING:
    from collections.abc import Callable

    from evorobo.evolve.problem import Problem
    from evorobo.genomes.messy import MessySpace
    from evorobo.genomes.space import GenomeSpace, Population
    from evorobo.tasks.modular.body import Body

MAX_CAP = 20


@dataclass(frozen=True)
class TaskConfig:
    """`[task]` keys of the modular robots: the arena (plane or stairs), the module cap, the
    episode's timing, the servos, the stairs and the cache."""
    arena: str = param("plane", choices=("plane", "stairs"))
    max_modules: int = param(8, min=1, max=MAX_CAP, help="module cap")
    duration: float = param(10.0, min=0.0, min_open=True, max=600.0, help="episode (s)")
    settle: float = param(1.0, min=0.0, help="settling time before fitness is measured (s)")
    timestep: float = param(0.002, min=0.0001, max=0.01)
    measure_share: float = param(2.0 / 3.0, min=0.0, min_open=True, max=1.0,
                                 help="final share of the post-settling time that is measured")
    hold: float = param(1.0, min=0.0, help="stairs: final seconds the climbing level must hold "
                                 "(at most the time after settling)")
    progress_weight: float = param(0.5, min=0.0, help="stairs: fitness per metre of progress")
    contact_gap: float = param(0.045, min=0.0, min_open=True, max=1.0,
                               help="stairs: largest module-centre height over the surface "
                                    "that counts as standing on it (m)")
    stairs_rise: float = param(0.05, min=0.0, min_open=True, max=0.5,
                               help="step height (m); default one module")
    stairs_depth: float = param(0.15, min=0.01, max=5.0, help="tread (m); default 3 modules")
    stairs_count: int = param(5, min=1, max=100)
    stairs_start: float = param(0.1, min=0.0, max=5.0, help="gap before the first step (m)")
    stairs_top: float = param(3.0, min=0.01, max=100.0, help="length of the last tread (m)")
    module_size: float = param(0.05, min=0.005, max=1.0)
    module_mass: float = param(0.1, min=0.001, max=100.0)
    joint_range: float = param(90.0, min=1.0, max=180.0, help="hinge limit (deg)")
    kp: float = param(2.0, min=0.0, min_open=True)
    kv: float = param(0.05, min=0.0)
    torque: float = param(1.0, min=0.0, min_open=True, help="servo torque limit (N m)")
    servo_speed: float = param(600.0, min=0.0, max=100_000.0,
                               help="servo speed limit (deg/s; 600 = 60 deg per 0.1 s; 0: none)")
    shrink: float = param(0.0015, min=0.0, max=0.01, help="collision box inset per face (m)")
    friction: float = param(1.0, min=0.0)
    offset_range: float = param(0.5, min=0.0, max=1.0, help="messy: largest joint offset")
    freq_min: float = param(0.25, min=0.0, min_open=True, help="messy: frequency range (Hz)")
    freq_max: float = param(1.0, min=0.0, min_open=True,
                            help="messy: highest frequency (a full-range sine at 1 Hz peaks at "
                                 "565 deg/s, within the servo limit)")
    gp_amplitude: float = param(0.7, min=0.0, max=1.0, help="gp: hinge amplitude")
    gp_frequency: float = param(1.0, min=0.0, min_open=True, help="gp: frequency (Hz)")
    cache_size: int = param(100_000, min=0, help="episodes remembered per worker")
    # The robust fitness (evorobo.tasks.modular.robust) and pushes (pushes): off by default,
    # recorded in a config only when set (older configs and hashes stay as they were).
    robust: bool = param(False, omit_default=True,
                         help="score each robot over a set of perturbed episodes (steps x "
                              "frictions x start poses): the mean, the worst beside it")
    robust_steps: tuple[float, ...] = param((0.001, 0.002, 0.004), omit_default=True,
                                            help="robust: time steps (s; each must divide "
                                                 "duration and settle)")
    robust_frictions: tuple[float, ...] = param((0.8, 1.0, 1.2), omit_default=True,
                                                help="robust: frictions (each > 0)")
    robust_poses: int = param(3, min=1, max=1000, omit_default=True,
                              help="robust: start poses K (pose 0 the task's own, the rest "
                                   "drawn: shifted and turned)")
    robust_offset: float = param(0.01, min=0.0, max=0.1, omit_default=True,
                                 help="robust: largest shift of a drawn start pose along x "
                                      "and y (m)")
    robust_yaw: float = param(10.0, min=0.0, max=180.0, omit_default=True,
                              help="robust: largest turn of a drawn start pose about the "
                                   "vertical (deg)")
    robust_design: str = param("full", choices=("full", "latin"), omit_default=True,
                               help="robust: full (every step x friction x pose) or latin "
                                    "(step i with friction i and pose i mod K)")
    robust_seed: int = param(0, min=0, omit_default=True, help="robust: seed of the poses")
    push_every: float = param(0.0, min=0.0, omit_default=True,
                              help="pushes: one random horizontal impulse in every interval "
                                   "of this many s after settling (0: none)")
    push_impulse: float = param(0.0, min=0.0, max=100.0, omit_default=True,
                                help="pushes: impulse of each push (N s)")
    push_seed: int = param(0, min=0, omit_default=True, help="pushes: seed of the draw")

    def validate(self) -> None:
        if self.settle >= self.duration:
            raise UserError("task.settle: must be < task.duration")
        if self.freq_min > self.freq_max:
            raise UserError("task.freq_min: must be <= task.freq_max")
        if self.shrink >= self.module_size / 4:
            raise UserError("task.shrink: must be < task.module_size / 4")
        rset = self._robust_set()
        if self.robust:
            rset.check(self.duration, self.settle)
        else:  # a bad value is refused even while the set is off; steps divide once it is on
            rset.check_values()
        if (self.push_every > 0) != (self.push_impulse > 0):
            raise UserError("task.push_every, task.push_impulse: set both (> 0) for pushes, "
                            "or neither")

    def _robust_set(self) -> RobustSet:
        return RobustSet(steps=tuple(self.robust_steps), frictions=tuple(self.robust_frictions),
                         poses=self.robust_poses, offset=self.robust_offset,
                         yaw=self.robust_yaw, design=self.robust_design, seed=self.robust_seed)

    @property
    def robust_set(self) -> RobustSet | None:
        """The robust fitness's episodes (`evorobo.tasks.modular.robust.RobustSet`), None when
        `robust` is off."""
        return self._robust_set() if self.robust else None

    @property
    def spec(self) -> ModuleSpec:
        return ModuleSpec(size=self.module_size, mass=self.module_mass,
                          joint_range=self.joint_range, kp=self.kp, kv=self.kv,
                          torque=self.torque, shrink=self.shrink, friction=self.friction,
                          max_speed=float(np.deg2rad(self.servo_speed)))

    @property
    def episode(self) -> Episode:
        return Episode(task=self.arena, duration=self.duration, settle=self.settle,
                       timestep=self.timestep, measure_share=self.measure_share,
                       hold=self.hold, progress_weight=self.progress_weight,
                       contact_gap=self.contact_gap,
                       stairs=Stairs(rise=self.stairs_rise, depth=self.stairs_depth,
                                     count=self.stairs_count, start=self.stairs_start,
                                     top=self.stairs_top),
                       push_every=self.push_every, push_impulse=self.push_impulse,
                       push_seed=self.push_seed)


@dataclass(frozen=True)
class MessyConfig:
    """`[genome] kind = "messy"` keys."""

    init_min: int = param(10, min=1, help="fewest genes at initialisation")
    init_max: int = param(40, min=1, help="most genes at initialisation")
    max_genes: int = param(150, min=1, max=100_000)
    value_sigma: float = param(0.1, min=0.0)
    p_value: float | None = param(None, min=0.0, max=1.0, help="None: 1/length")
    p_locus: float = param(0.02, min=0.0, max=1.0)
    p_add: float = param(0.02, min=0.0, max=1.0)
    p_drop: float = param(0.02, min=0.0, max=1.0)
    template_seed: int = param(0, min=0, help="seed of the initial template")
    template: str = param("competitive", choices=("competitive", "fixed"),
                          help="competitive: the best solution so far fills unnamed loci")

    def validate(self) -> None:
        if not self.init_min <= self.init_max <= self.max_genes:
            raise UserError("genome.init_max: need init_min <= init_max <= max_genes")


@dataclass(frozen=True)
class BodyGPConfig(GPConfig):
    """`[genome] kind = "gp"` keys, with limits sized for body trees (a body has at most 20
    modules, so deep or huge trees only add unexpressed code)."""

    max_depth: int = param(10, min=0, max=64, help="hard depth limit (terminal = 0)")
    max_size: int = param(300, min=1, max=32000, help="hard limit on nodes")
    init_min_depth: int = param(2, min=0, max=64)
    init_max_depth: int = param(5, min=0, max=64)


GENOME_KINDS = {"messy": MessyConfig, "gp": BodyGPConfig}
MAXIMIZE = True
FITNESS_LABEL = "locomotion fitness (plane: distance, m; stairs: climbing level)"
PLAYER = Path(__file__).with_name("player.js")  # draws what `replay` returns


def replay(task: TaskConfig, genome_config: dict, genome: Any, seed: int) -> dict:
    """A stored genome replayed for the report's player:
    a body simulated again in MuJoCo."""
    from evorobo.tasks.modular.replay import replay as run

    return run(task, genome_config, genome, body_decoder)


def messy_space(task: TaskConfig, cfg: MessyConfig) -> MessySpace:
    """The messy GA's genome space for this task (its template drawn from `template_seed`)."""
    from evorobo.genomes.messy import MessySpace

    n = encode_messy.n_loci(task.max_modules)
    return MessySpace(n, encode_messy.template(task.max_modules, cfg.template_seed),
                      init_genes=(cfg.init_min, cfg.init_max), max_genes=cfg.max_genes,
                      value_sigma=cfg.value_sigma, p_value=cfg.p_value, p_locus=cfg.p_locus,
                      p_add=cfg.p_add, p_drop=cfg.p_drop,
                      competitive=cfg.template == "competitive")


def body_decoder(task: TaskConfig,
                 genome: dict) -> tuple[GenomeSpace, Callable[[Population, int], Body]]:
    """(space, decode(pop, i) -> Body) for a genome section."""
    kind = genome.get("kind")
    rest = {k: v for k, v in genome.items() if k != "kind"}
    if kind == "messy":
        space = messy_space(task, section(MessyConfig, rest, "genome"))

        def decode(pop, i):
            return encode_messy.decode(space.expressed(pop, i), task.max_modules,
                                       task.offset_range, (task.freq_min, task.freq_max))
        return space, decode
    if kind == "gp":
        from evorobo.genomes.gp_space import GPSpace

        space = GPSpace(encode_gp.MODULAR_PSET, section(BodyGPConfig, rest, "genome"))

        def decode(pop, i):
            return encode_gp.decode(space.tree(pop, i), task.max_modules, task.gp_amplitude,
                                    task.gp_frequency)
        return space, decode
    raise UserError(f"genome.kind: the modular task takes messy or gp, found {kind!r}")


def build(task: TaskConfig, genome: dict) -> Problem:
    """The modular task's `Problem`: bodies decoded from the genome (messy or GP), scored in
    MuJoCo; `develop` gives the body of a genome."""
    from evorobo.evolve.problem import Problem
    from evorobo.tasks.modular.evaluator import ModularEvaluator

    space, decode = body_decoder(task, genome)
    from evorobo.tasks.modular.robust import runner

    evaluate = ModularEvaluator(decode, task.spec, task.episode, task.cache_size,
                                runner=runner(task.robust_set), robust=task.robust)
    # Each body's episode depends only on its genome (and the template it travels with), so a
    # generation may be scored in chunks; the competitive template learns from the whole
    # generation in the loop's process (`observe`).
    return Problem(space=space, evaluate=evaluate, maximize=True, success=None,
                   name=f"modular-{task.arena}", split="genome",
                   observe=getattr(space, "observe", None),
                   # cache off (cache_size 0): every episode simulated, scored in chunks too
                   key=(lambda pop, i: decode(pop, i).key()) if task.cache_size > 0 else None,
                   develop=decode)  # the body a genome develops into, for the study's analyses
