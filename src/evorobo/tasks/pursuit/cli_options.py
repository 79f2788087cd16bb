"""The options of the `evorobo pursuit ...` commands (and `evorobo bench pursuit`), declared once
with `config.param`: `evorobo.options.add_params` builds the parser's options from them and
`evorobo.options.checked` checks the parsed values, so that a bad value is one line naming the
option and exit status 2 before any work starts. Checks that a range cannot say (a case name in
any letter case, an integration step that divides the sensor period) are each class's
`validate()`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.tasks.pursuit.model import (
    CASES,
    DETECTS,
    INTEGRATORS,
    SENSOR_AXES,
    STOPS,
    TARGETS,
    TURNS,
    check_combination,
    check_dt,
)

if TYPE_CHECKING:
    import numpy as np

    from evorobo.tasks.pursuit.model import Arena

SEED_MAX = 2**64 - 1  # the kernels' counter-based random numbers take a 64-bit seed
SECONDS_MAX = 3600.0
EXACT_DT = 0.05  # the exact kernel's contact sub-interval chosen by the step study (docs)


def case_of(text: object, key: str = "--case") -> str:
    """A case name (A or B, either letter case), checked."""
    case = str(text).upper()
    if case not in CASES:
        raise UserError(f"{key}: unknown case {text!r} (choose A or B)")
    return case


def cases_of(text: object, key: str) -> list[str]:
    """A list of distinct cases: A, B or A,B."""
    cases = [c.strip().upper() for c in str(text).split(",") if c.strip()]
    if not cases or any(c not in CASES for c in cases) or len(set(cases)) != len(cases):
        raise UserError(f"{key}: unknown case {text!r} (choose A, B or A,B)")
    return cases


def step(key: str, value: float | str) -> float:
    """An integration step that divides the sensor period (0.1 s)."""
    return check_dt(value, 0.1, key)


@dataclass(frozen=True, kw_only=True)
class Model:
    """The one table of the model's readings (`tasks/pursuit/model.py`): every command that takes
    model options (`evorobo pursuit eval|show|classify|dt-study|landscape`, `evorobo bench
    pursuit`, and any command added later, such as `pursuit census`) adds them with
    `add_params(parser, cls, MODEL_NAMES)` on a subclass of `Model` and passes `arena_keys()` to
    `Arena`. A field's name is the `Arena` field's (and the `[task]` key's), so a reading added
    here appears as `--its-name` in every such command."""

    sensor_axis: str = param("radial", choices=SENSOR_AXES, help="radial (default) or heading")
    target: str = param("two-wheeled", choices=TARGETS,
                        help="two-wheeled (default) or heading-walk")
    turn: str = param("spin", choices=TURNS, help="the robot's turns: spin (in place, default), "
                                                  "pivot (about the inner wheel) or arc (the "
                                                  "inner wheel at --arc-inner of the outer)")
    backward_speed: float = param(1.0, min=0.0, max=1.0,
                                  help="MOVE_B's speed as a fraction of MOVE_F's (default 1)")
    stop: str = param("coast", choices=STOPS,
                      help="the robot's STOP: coast (default) or brake")
    arc_inner: float = param(0.5, min=0.0, max=1.0, max_open=True,
                             help="--turn arc: the inner wheel's torque as a fraction of the "
                                  "outer's (default 0.5)")
    target_drive: float = param(0.0, min=0.0, max=1.0,
                                help="the two-wheeled target's centre speed while it turns, as "
                                     "a fraction of its top speed (default 0: it spins in "
                                     "place; 1: it drives on at full speed)")
    sensor_sd_deg: float = param(1.0, min=0.0, max=90.0,
                                 help="recognition error sd, deg (default 1)")
    sensor_clip_deg: float = param(3.0, min=0.0, max=90.0,
                                   help="recognition error clipped to +- this, deg (default 3)")
    sensor_detect: str = param("centre", choices=DETECTS,
                               help="ON for the target's centre in the wedge (centre, default) "
                                    "or its disc overlapping it (disc)")
    sensor_range: float | None = param(None, min=0.0, min_open=True,
                                       help="m: a sensor sees nothing beyond it (default: "
                                            "unbounded)")

    def validate(self) -> None:
        """A reading given where it does not apply (--arc-inner without --turn arc,
        --target-drive with the heading-walk target)."""
        check_combination(self.turn, self.arc_inner, self.target, self.target_drive,
                          lambda name: "--" + name.replace("_", "-"))

    def arena_keys(self) -> dict:
        """The readings as `Arena` keyword arguments."""
        return {f.name: getattr(self, f.name) for f in fields(Model)}

    def off_default(self) -> dict:
        """The readings that differ from the model's defaults (what names a reading)."""
        return {f.name: getattr(self, f.name) for f in fields(Model)
                if getattr(self, f.name) != f.default}


MODEL_NAMES = tuple(f.name for f in fields(Model))


@dataclass(frozen=True, kw_only=True)
class Individual(Model):
    """One robot: its case, tree, morphology and integrator."""

    case: str = param("A", help="A (robot 0.2, target 0.1 m/s) or B (reverse)")
    tree: str = param(help="S-expression, e.g. '(if (not L) TURN_L MOVE_F)'")
    morph: str = param(help="aL,bL,gL,aR,bR,gR in degrees")
    dt: float | None = param(None, help="integration step, s (exact: the sub-interval while "
                                        "the bodies touch; default 0.05; must divide 0.1)")
    integrator: str = param("exact", choices=INTEGRATORS, help="exact (default) or rk4")

    def validate(self) -> None:
        """The case, the step and the readings."""
        super().validate()
        case_of(self.case)
        if self.dt is not None:
            step("--dt", self.dt)

    def arena(self, **kw: Any) -> Arena:
        """The arena these options describe."""
        from evorobo.tasks.pursuit.model import Arena

        dt = EXACT_DT if self.dt is None else self.dt
        return Arena(case_of(self.case), dt=dt, integrator=self.integrator,
                     **self.arena_keys(), **kw)

    def robot(self) -> tuple[Arena, np.ndarray, np.ndarray]:
        """(arena, decision table, morphology) of these options (a bad tree or morphology: a
        one-line error)."""
        from evorobo.tasks.pursuit.genome import parse_morph, parse_tree, table_of

        return self.arena(), table_of(parse_tree(self.tree)), parse_morph(self.morph)


INDIVIDUAL_NAMES = ("case", "tree", "morph", "dt", "integrator", *MODEL_NAMES)


@dataclass(frozen=True, kw_only=True)
class Eval(Individual):
    """`pursuit eval`."""

    trials: int = param(4, min=1, max=100000, help="trials (default 4)")
    seed: int = param(0, min=0, max=SEED_MAX)


@dataclass(frozen=True, kw_only=True)
class Show(Individual):
    """`pursuit show`."""

    seconds: float = param(30.0, min=0.1, max=SECONDS_MAX, help="length of the trial, s")
    seed: int = param(0, min=0, max=SEED_MAX)


@dataclass(frozen=True, kw_only=True)
class Classify(Individual):
    """`pursuit classify`; `seed` and `min_share` None: the symmetry study's."""

    trials: int = param(5, min=1, max=10000, help="traced trials (default 5)")
    seed: int | None = param(None, min=0, max=SEED_MAX)
    min_share: float | None = param(None, min=0.0, max=1.0, min_open=True,
                                    help="share of the samples from which a sensor state "
                                         "counts as met (default 0.01)")


@dataclass(frozen=True, kw_only=True)
class DtStudy(Model):
    """`pursuit dt-study`."""

    case: str = param("A", help="A or B")
    genomes: int = param(100, min=1, max=100000, help="random genomes (default 100)")
    trials: int = param(4, min=1, max=1000, help="trials a genome (default 4)")
    integrator: str = param("exact", choices=INTEGRATORS, help="exact (default) or rk4")
    seed: int = param(2024, min=0, max=SEED_MAX)

    def validate(self) -> None:
        """The case and the readings."""
        super().validate()
        case_of(self.case)


@dataclass(frozen=True, kw_only=True)
class Landscape(Model):
    """`pursuit landscape` (its budget and population are checked by the landscape's own
    `Budget`)."""

    case: str = param("A,B", help="A, B or A,B (default A,B)")
    dt: float | None = param(None, help="contact sub-interval, s (default: the symmetry "
                                        "study's, A 0.05, B 0.02)")
    budget: float = param(1.0, min=0.0, min_open=True,
                          help="scales the CMA-ES and sampling budgets (default 1: both cases "
                               "in about 8 minutes on a quiet 2-core machine)")
    popsize: int | None = param(None, help="CMA-ES's first population (default pycma's, "
                                           "4 + 3 ln d)")
    validate_trials: int = param(200, min=100, max=100000,
                                 help="fresh trials each optimum is re-measured on (at least "
                                      "100)")
    seed: int = param(2020, min=0, max=SEED_MAX)

    def validate(self) -> None:
        """The cases, the step and the readings."""
        super().validate()
        cases_of(self.case, "--case")
        if self.dt is not None:
            step("--dt", self.dt)


@dataclass(frozen=True, kw_only=True)
class Census(Model):
    """`pursuit census` (the band is parsed by the census itself: `census.parse_band`)."""

    case: str = param("A,B", help="A, B or A,B (default A,B)")
    dt: float | None = param(None, help="contact sub-interval, s (default: the symmetry "
                                        "study's, A 0.05, B 0.02)")
    band: str | None = param(None, help="LO,HI: the fitness band (default the chapter's: "
                                        "A 0.17,0.27, B 0.23,0.33)")
    budget: int = param(40000, min=1, max=10**8, help="uniform random robots (default 40000)")
    trials: int = param(40, min=1, max=100000,
                        help="fresh trials every candidate is re-measured on (default 40)")
    perturbations: int = param(40, min=1, max=100000,
                               help="morphology perturbations per class optimum (default 40)")
    seed: int = param(2030, min=0, max=SEED_MAX)

    def validate(self) -> None:
        """The cases and the step."""
        cases_of(self.case, "--case")
        if self.dt is not None:
            step("--dt", self.dt)
