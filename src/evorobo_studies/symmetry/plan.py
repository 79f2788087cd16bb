"""The symmetry study's plan: the experiments of a set of parameters (one per case and G-P
noise ratio, `make_specs`), their configs (`raw_config`) and their progress-bar labels
(`label`); `study.run_specs` runs them."""

from __future__ import annotations

from evorobo_studies.symmetry.presets import SymmetryParams


def make_specs(params: SymmetryParams, prefix: str, noise_runs: int | None = None,
               configs: bool = True) -> list[dict]:
    """One experiment per case and noise ratio of `params`: `{name, case, noise, config}`;
    `noise_runs`: the runs of the ratios other than 0 (None: `params.runs`); without `configs`
    the names only (config None: a seeded variant's config draws its seed morphologies)."""
    specs = []
    for case in params.cases:
        for ratio in params.noise:
            runs = params.runs if ratio == 0 or noise_runs is None else noise_runs
            name = (f"{prefix}-{case}-noise{ratio:03d}-{params.tag()}"
                    f"{name_suffix(params, ratio)}")
            specs.append({"name": name, "case": case, "noise": ratio,
                          "config": raw_config(params, name, case, ratio, runs) if configs
                          else None})
    return specs


def name_suffix(params: SymmetryParams, ratio: int) -> str:
    """The experiment name's suffix naming the readings of a variant (`variants.name_suffix`)."""
    from evorobo_studies.symmetry.variants.analysis import name_suffix as suffix

    return suffix(params, ratio)


def raw_config(params: SymmetryParams, name: str, case: str, ratio: int, runs: int) -> dict:
    """The raw config of one experiment: case `case`, G-P noise `ratio` %, `runs` runs."""
    task = {"kind": "pursuit", "case": case, "trials": params.trials, "dt": params.dt(case),
            "gp_noise": ratio / 100.0, "sensor_axis": params.sensor_axis,
            "target": params.target}
    task.update(dict(params.model))  # the model readings (variants.MODEL_READINGS), if any
    if ratio > 0:  # at noise 0 the G-P readings change nothing: the baseline's experiment
        task.update(gp_noise_mode=params.gp_mode, gp_noise_sd=params.gp_sd,
                    gp_noise_clip=params.gp_clip)
    genome = {"kind": "pursuit"}
    if params.mutation_unit != "offspring":  # the search readings only when they are read
        genome["mutation_unit"] = params.mutation_unit
    if params.morph_mutation != "gaussian":
        genome["morph_mutation"] = params.morph_mutation
    if params.mutation_depth != 3:
        genome["mutation_depth"] = params.mutation_depth
    if params.seed_kind:  # the seeded test: the chapter's robot in generation 0
        from evorobo_studies.symmetry.variants.seeding import SEED_TREES, seed_pool

        genome.update(seed_tree=SEED_TREES[params.seed_kind],
                      seed_morphs=[list(m) for m in seed_pool(params.seed_kind, task,
                                                              params.seed)],
                      seed_share=params.seed_share)
    return {
        "experiment": {"name": name, "seed": params.seed, "runs": runs,
                       "description": f"symmetry study: case {case}, G-P noise {ratio} %"},
        "task": task,
        "genome": genome,
        "evolution": {"population": params.population, "generations": params.generations,
                      "selection": "truncation", "selection_ratio": params.selection_ratio,
                      "crossover": params.crossover, "mutation": params.mutation,
                      "elitism": params.elitism, "stop_at_success": False,
                      "top_k": params.top_k},
    }


def label(spec: dict) -> str:
    """An experiment's line on the progress bar."""
    return f"case {spec['case']}, G-P noise {spec['noise']} %"
