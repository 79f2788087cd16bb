"""The symmetry study's presets: its parameters (`SymmetryParams`), the full and quick sizes,
and what the chapter reports (`CHAPTER`, the values the tables are read beside)."""

from __future__ import annotations

from dataclasses import dataclass

# What the chapter reports (docs/symmetry-study.md, "Results beside the chapter"); None where the
# text gives no number.
CHAPTER = {
    "fitness": {"A": 0.218, "B": 0.278},
    "type_i": {"A": 0.525, "B": None},
    "incidence": {"A": 0.100, "B": 0.575},
    "within_10deg": {"A": 0.25, "B": 0.90},
    "corr_theta_fitness": {"A": 0.31, "B": 0.38},  # A: the related report; B: the chapter
}


@dataclass(frozen=True)
class SymmetryParams:
    """The study's parameters: sizes, selection and variation, integration steps, the analysis,
    and the readings the chapter leaves open (a variant's knobs)."""
    runs: int = 20
    population: int = 300
    generations: int = 300
    # The chapter's "selection ratio 0.8" read as: 80 % of each generation is culled and the best
    # 20 % breed (truncation 0.2). The other reading (the best 80 % breed) was run first and gave
    # no progress over random robots (docs/symmetry-study.md); `--selection-ratio` restores it.
    cull: float = 0.8
    elitism: int = 3  # not given in the source: keeps good robots through unlucky trials
    crossover: float = 0.3
    mutation: float = 0.1
    trials: int = 2
    dt_a: float = 0.05  # integration steps chosen by the accuracy study (docs/symmetry-study.md)
    dt_b: float = 0.02
    top_k: int = 10
    seed: int = 2008
    reeval_trials: int = 20
    cases: tuple[str, ...] = ("A", "B")
    noise: tuple[int, ...] = (0, 25, 50, 75, 100)
    # Readings the source leaves open (docs/symmetry-study.md, "Readings, variants and verdicts");
    # each is a variant's knob (variants.py).
    sensor_axis: str = "radial"  # "heading": the first model's reading
    target: str = "two-wheeled"  # "heading-walk": the first model's target
    gp_mode: str = "share"  # the G-P ratio as the share of disturbed developments; or "scale"
    gp_sd: float = 1.0 / 3.0  # deg, sd of the G-P disturbance (clipped to +-gp_clip)
    gp_clip: float = 1.0
    # Search readings (docs/symmetry-study.md, "Model or search"): the genome space's keys, at
    # today's values by default
    mutation_unit: str = "offspring"  # the mutation ratio per offspring; or "node" (per node/gene)
    morph_mutation: str = "gaussian"  # a morphology mutation: Gaussian steps; or "uniform"
    mutation_depth: int = 3  # depth of the subtrees grown by tree mutation
    # The seeded test (seeding.py): generation 0 holds seed_share of the chapter's robot whose
    # structure is seed_kind ("II": Table 4's tree, case B; "I-forward": Table 3's, case A)
    seed_kind: str = ""
    seed_share: float = 0.1
    # The model's [task] readings off their defaults, as (key, value) pairs (variants.py,
    # MODEL_READINGS: the readings never tried); () reads every default
    model: tuple[tuple[str, object], ...] = ()
    classify: str = "met"  # Type I/II on the states met in traces (classify.py); or "table"
    classify_trials: int = 5  # traced trials per elite for the met-state classification
    variant: str = "baseline"  # the name of the set of readings (variants.VARIANTS)

    def dt(self, case: str) -> float:
        return self.dt_a if case == "A" else self.dt_b

    @property
    def selection_ratio(self) -> float:
        return round(1.0 - self.cull, 12)

    def tag(self) -> str:
        return (f"p{self.population}g{self.generations}n{self.trials}"
                f"c{round(100 * self.cull)}e{self.elitism}")


FULL = SymmetryParams()


# About 1.5 min on the loaded 2-core machine with the exact kernel (docs/symmetry-study.md): large
# enough that most elites are classified (Type I in both cases), too small for Type II to be
# more than rare; the noise ratio 50 % gets QUICK_NOISE_RUNS runs per case.
QUICK = SymmetryParams(runs=6, population=100, generations=60, trials=2, top_k=5,
                       reeval_trials=8, noise=(0, 50))


QUICK_NOISE_RUNS = 3
