"""The Jefferson study's preset: the experiment at Jefferson et al.'s scale (ours where the record
is silent: selection, elitism, rates; docs/memory-study.md), the quick version, and the options
that map to config keys."""

from __future__ import annotations

SEED = 1991

# Ours where the record is silent (selection, elitism, rates): docs/memory-study.md.
FULL = {
    "task": {"kind": "ant", "trail": "johnmuir", "steps": 200},
    "genome": {"kind": "bits", "states": 32},
    "evolution": {"population": 65_536, "generations": 1000, "selection": "tournament",
                  "tournament_size": 3, "crossover": 1.0, "mutation": 0.0, "elitism": 1,
                  "top_k": 10},
}
QUICK = {"population": 1024, "generations": 15}
# `--selection truncation` without `--truncation-ratio`: the best half breeds, about the
# selection intensity of the tournaments of 3 (0.80 against 0.85; Blickle & Thiele 1995).
TRUNCATION_RATIO = 0.5

# option -> (config key, value for the config)
OPTIONS = {
    "population": "evolution.population",
    "states": "genome.states",
    "generations": "evolution.generations",
    "trail": "task.trail",
    "steps": "task.steps",
    "selection": "evolution.selection",
    "truncation_ratio": "evolution.selection_ratio",
    "tournament_size": "evolution.tournament_size",
    "elitism": "evolution.elitism",
    "mutation": "genome.bit_rate",
    "crossover": "evolution.crossover",
    "runs": "experiment.runs",
}
