"""The symmetry study's readings as variants, the sensitivity table and the verdict table.

Each reading the chapter leaves open is a field of `SymmetryParams`; a *variant* is a named set
of them (`VARIANTS`). `evorobo study symmetry --variant NAME[,NAME...]` runs each into the same
database. Experiment names: a variant that changes the selection or N gets them in the settings
tag (`...p300g300n5c80e3`, as `--trials 5` would); a variant that changes the model or the G-P
noise gets a suffix naming the readings (`...-axis-heading-target-walk`, `...-gp-scale1c1`),
so two variants with the same runs share them (the G-P readings change nothing at noise 0, so
the noise-0 experiments of `gp-*` are the baseline's), and analysis-only readings
(`table-class`) reuse the baseline's runs.

The sensitivity table gives, per variant with stored runs: elite fitness A and B as selected
(on the generation's own N trials) and re-measured (fresh trials, no G-P noise), the Type I share
in A, the incidence of functional symmetry in A and B, the share of B's symmetric elites with
theta_cpa within 10 deg and corr(theta_cpa, F) in B, each with a 95 % interval; the chapter's
values in the first row.

Verdicts (`verdicts`): each claim of the chapter gets a statistic with a 95 % interval and one of
"reproduced", "partly", "not reproduced" by the rule written beside it (`RULES`); when variants
with stored runs disagree, the verdict is "depends on a reading", naming where it holds.
"""

from __future__ import annotations

import math

import numpy as np

# name -> (what it reads differently, SymmetryParams overrides)
VARIANTS: dict[str, tuple[str, dict]] = {
    "baseline": ("the study's readings: 80 % culled (the best 20 % breed), elitism 3, N = 2, "
                 "radial sensor axis, two-wheeled target, G-P noise as the share of disturbed "
                 "developments (sd 1/3 deg, clipped to +-1 deg), Type I/II on the met states",
                 {}),
    "table-class": ("Type I/II from the whole 4-entry table (the study's first reading); "
                    "analysis only, the baseline's runs", {"classify": "table"}),
    "n5": ("N = 5 trials per evaluation", {"trials": 5}),
    "n10": ("N = 10 trials per evaluation", {"trials": 10}),
    "keep80": ("selection ratio read literally: the best 80 % are kept and breed",
               {"cull": 0.2}),
    "keep80-n5": ("the literal selection reading at N = 5", {"cull": 0.2, "trials": 5}),
    "gp-sd1": ("G-P noise: share of disturbed developments, sd 1 deg clipped to +-1 deg",
               {"gp_sd": 1.0}),
    "gp-scale": ("G-P noise: every development disturbed, sd = ratio x 1 deg, clipped to +-1 deg",
                 {"gp_mode": "scale", "gp_sd": 1.0}),
    "heading-axis": ("sensor axis at gamma from the heading (the first model's)",
                     {"sensor_axis": "heading"}),
    "walk-target": ("target: full speed, random heading walk (the first model's)",
                    {"target": "heading-walk"}),
    "old-model": ("both readings of the first model (heading axis, heading-walk target; "
                  "exact integrator)", {"sensor_axis": "heading", "target": "heading-walk"}),
    # the search readings (docs/symmetry-study.md, "Model or search"): the same model, another
    # reading of the variation
    "mut-node": ("mutation ratio 0.1 read per node and gene: every offspring has each tree node "
                 "point-mutated and each morphology gene mutated with probability 0.1 (no "
                 "offspring-wise mutation)", {"mutation": 0.0, "mutation_unit": "node"}),
    "mut60": ("mutation ratio per offspring 0.6 instead of 0.1 (with crossover 0.3, 10 % "
              "copies)", {"mutation": 0.6}),
    "morph-uniform": ("a morphology mutation redraws one gene uniformly over its range instead "
                      "of a Gaussian step (sd 10 % of the range) of every gene",
                      {"morph_mutation": "uniform"}),
    "mutdepth1": ("tree mutation grows subtrees of depth 1 instead of 3",
                  {"mutation_depth": 1}),
    # the seeded test (seeding.py): the baseline, generation 0 seeded with the chapter's robot
    "seeded-II": ("case B only: generation 0 holds 10 % (--seed-share) copies of Table 4's tree "
                  "on random morphologies that classify as Type II, the rest the baseline's",
                  {"seed_kind": "II", "cases": ("B",), "noise": (0,)}),
    "seeded-I": ("case A only: generation 0 holds 10 % (--seed-share) copies of Table 3's tree "
                 "on random morphologies that classify as forward Type I, the rest the "
                 "baseline's", {"seed_kind": "I-forward", "cases": ("A",),
                               "noise": (0,)}),
    # the seeded test under the reading where Type II is B's optimum at about the chapter's
    # fitness (the heading-walk target: B's landscape optimum 0.251, Table 2 0.278)
    "seeded-II-walk": ("case B only, the heading-walk target at full speed (walk-target's): "
                       "generation 0 holds 10 % (--seed-share) copies of Table 4's tree on "
                       "random morphologies that classify as Type II, the rest walk-target's",
                       {"seed_kind": "II", "cases": ("B",), "noise": (0,),
                        "target": "heading-walk"}),
}

# -- the readings never tried (docs/symmetry-study.md, "The readings never tried"): the
# model's [task] keys off their defaults, as SymmetryParams.model; each also a landscape reading
# (`evorobo pursuit landscape` with the options of MODEL_READINGS[name])
MODEL_READINGS: dict[str, tuple[str, tuple[tuple[str, object], ...]]] = {
    "target-drive": ("the two-wheeled target keeps driving at full speed while it turns "
                     "(target_drive 1: turns at the spin's rate, the centre at the target's top "
                     "speed)", (("target_drive", 1.0),)),
    "sd3": ("recognition error sd 3 deg (clipped to +-3 deg) instead of 1",
            (("sensor_sd_deg", 3.0),)),
    "sd5": ("recognition error sd 5 deg (clipped to +-3 deg) instead of 1",
            (("sensor_sd_deg", 5.0),)),
    "disc": ("a sensor is ON when the target's disc overlaps its wedge, not only its centre",
             (("sensor_detect", "disc"),)),
    "range1": ("a sensor sees nothing beyond 1 m (twice D)", (("sensor_range", 1.0),)),
    "arc50": ("arc turns: the inner wheel at half the outer's torque",
              (("turn", "arc"), ("arc_inner", 0.5))),
    "pivot": ("pivot turns: the inner wheel stands, the outer drives", (("turn", "pivot"),)),
    "back50": ("MOVE_B at half the forward speed", (("backward_speed", 0.5),)),
    "brake": ("STOP brakes at once instead of coasting", (("stop", "brake"),)),
    "pivot-back50": ("pivot turns and MOVE_B at half the forward speed",
                     (("turn", "pivot"), ("backward_speed", 0.5))),
}
VARIANTS.update({name: (what, {"model": model}) for name, (what, model) in
                 MODEL_READINGS.items()})
# How each model reading shows in an experiment's name (in this order; `model_tags`).
MODEL_TAGS = {
    "turn": lambda v, m: f"arc{100 * m.get('arc_inner', 0.5):g}" if v == "arc" else v,
    "backward_speed": lambda v, m: f"back{100 * v:g}",
    "stop": lambda v, m: v,
    "target_drive": lambda v, m: f"tdrive{100 * v:g}",
    "sensor_sd_deg": lambda v, m: f"sd{v:g}",
    "sensor_clip_deg": lambda v, m: f"clip{v:g}",
    "sensor_detect": lambda v, m: v,
    "sensor_range": lambda v, m: f"range{v:g}",
}
MODEL_DEFAULTS = {"turn": "spin", "backward_speed": 1.0, "stop": "coast", "arc_inner": 0.5,
                  "target_drive": 0.0, "sensor_sd_deg": 1.0, "sensor_clip_deg": 3.0,
                  "sensor_detect": "centre", "sensor_range": None}


def model_tags(model) -> list[str]:
    """The name parts of a variant's model readings (`SymmetryParams.model`): none for a
    reading at its default, so a variant that reads the defaults shares the baseline's runs."""
    m = dict(model)
    unknown = set(m) - set(MODEL_DEFAULTS)
    if unknown:
        raise ValueError(f"model readings without a name tag: {sorted(unknown)}")
    return [tag(m[k], m) for k, tag in MODEL_TAGS.items()
            if k in m and m[k] != MODEL_DEFAULTS[k]]


# The landscape readings of the readings never tried, with the two GP variants of the first model
# that never ran through the landscape: name -> (Arena keyword arguments, what it reads).
LANDSCAPE_READINGS: dict[str, tuple[dict, str]] = {
    "walk-target": ({"target": "heading-walk"}, "the heading-walk target at full speed"),
    "old-model": ({"sensor_axis": "heading", "target": "heading-walk"},
                  "the first model: heading sensor axis, heading-walk target"),
    **{name: (dict(model), what) for name, (what, model) in MODEL_READINGS.items()},
}


def landscape_options(name: str) -> list[str]:
    """The `evorobo pursuit landscape` options of a landscape reading (LANDSCAPE_READINGS)."""
    out = []
    for key, value in LANDSCAPE_READINGS[name][0].items():
        out += ["--" + key.replace("_", "-"), f"{value:g}" if isinstance(value, float)
                else str(value)]
    return out


READING_FIELDS = ("trials", "cull", "sensor_axis", "target", "gp_mode", "gp_sd", "gp_clip",
                  "classify", "mutation", "mutation_unit", "morph_mutation", "mutation_depth",
                  "seed_kind", "model")
# The seeded test's variants: tests of the model, not readings of the chapter, so they are
# shown in the sensitivity table but take no part in the verdicts.
SEEDED_VARIANTS = ("seeded-II", "seeded-I", "seeded-II-walk")
# Those under the default model: the causes of the baseline's verdicts read only these (a seeded
# test under another reading is that reading's evidence, shown beside them).
DEFAULT_SEEDED = ("seeded-II", "seeded-I")
# The variants that read the search differently (the model is the baseline's): their runs are
# measured against the landscape optimum (evorobo_studies.symmetry.search.analysis).
SEARCH_VARIANTS = ("baseline", "mut-node", "mut60", "morph-uniform", "mutdepth1")


def variant_params(params, name: str):
    """`params` (size, seed, cases, noise from the preset and options) with variant `name`'s
    readings: the baseline's for every reading the variant does not name."""
    import dataclasses

    from evorobo.errors import UserError

    if name not in VARIANTS:
        raise UserError(f"--variant: unknown variant {name!r} (choose among "
                        f"{', '.join(VARIANTS)})")
    full = type(params)()  # the full preset's readings (symmetry.FULL = SymmetryParams())
    kw = {f: getattr(full, f) for f in READING_FIELDS if f not in ("trials", "cull")}
    kw.update(VARIANTS[name][1])
    if "cases" in kw:  # a seeded variant runs its own case (of those asked, if any)
        kw["cases"] = tuple(c for c in params.cases if c in kw["cases"]) or kw["cases"]
    return dataclasses.replace(params, variant=name, **kw)


def parse_variants(text) -> list[str]:
    """The variant names of `--variant` (`all`: every one); an unknown name is a `UserError`."""
    from evorobo.errors import UserError

    names = [v.strip() for v in str(text).split(",") if v.strip()]
    if names == ["all"]:
        return list(VARIANTS)
    if not names:
        raise UserError(f"--variant: expected a variant name, got {text!r}")
    for n in names:
        if n not in VARIANTS:
            raise UserError(f"--variant: unknown variant {n!r} (choose among "
                            f"{', '.join(VARIANTS)}, or all)")
    return list(dict.fromkeys(names))


def name_suffix(params, ratio: int) -> str:
    """The experiment-name suffix of the readings that the settings tag does not carry."""
    parts = []
    if params.sensor_axis != "radial":
        parts.append(f"axis-{params.sensor_axis}")
    if params.target != "two-wheeled":
        parts.append("target-walk" if params.target == "heading-walk" else
                     f"target-{params.target}")
    if ratio > 0 and (params.gp_mode, params.gp_sd, params.gp_clip) != ("share", 1.0 / 3.0,
                                                                          1.0):
        parts.append(f"gp-{params.gp_mode}{params.gp_sd:g}c{params.gp_clip:g}")
    # the search readings (docs/symmetry-study.md, "Model or search")
    if params.mutation_unit == "node":
        parts.append("mut-node")
    elif round(params.mutation, 9) != 0.1:
        parts.append(f"mut{100 * params.mutation:g}")
    if params.morph_mutation != "gaussian":
        parts.append(f"morph-{params.morph_mutation}")
    if params.mutation_depth != 3:
        parts.append(f"mutdepth{params.mutation_depth}")
    if params.seed_kind:
        from evorobo_studies.symmetry.variants.seeding import NAME

        parts.append(f"seeded-{NAME[params.seed_kind]}{100 * params.seed_share:g}")
    parts += model_tags(params.model)  # the readings never tried
    return "".join(f"-{p}" for p in parts)


# -- intervals ------------------------------------------------------------------------------------

REPS = 1000


def boot(stat, *samples, reps: int = REPS, seed: int = 0):
    """95 % percentile interval of stat(*samples), resampling whole runs within each sample
    (`evorobo.stats.intervals.run_bootstrap`)."""
    from evorobo.stats.intervals import run_bootstrap

    return run_bootstrap(stat, *samples, reps=reps, seed=seed)


def mean_of(key):
    """A statistic: the mean of `key` over the rows that have it (nan when none)."""
    def f(rows):
        v = [r[key] for r in rows if r.get(key) is not None]
        return float(np.mean(v)) if v else float("nan")
    return f


def share_of(pred):
    """A statistic: the share of the rows for which `pred` holds (nan when none)."""
    def f(rows):
        return sum(bool(pred(r)) for r in rows) / len(rows) if rows else float("nan")
    return f


def corr_theta(rows):
    """The correlation of |theta_cpa| and fitness over the symmetric rows (nan under three)."""
    sym = [r for r in rows if r["symmetric"] and r["theta_cpa"] is not None]
    if len(sym) < 3:
        return float("nan")
    t = np.abs([r["theta_cpa"] for r in sym])
    f = np.array([r["fitness"] for r in sym])
    if t.std() == 0 or f.std() == 0:
        return float("nan")
    return float(np.corrcoef(t, f)[0, 1])


def within10(rows):
    """The share of the symmetric rows with |theta_cpa| within 10 degrees (nan when none)."""
    sym = [r for r in rows if r["symmetric"] and r["theta_cpa"] is not None]
    return sum(abs(r["theta_cpa"]) <= 10 for r in sym) / len(sym) if sym else float("nan")


def _is_i(r):
    return r["kind"] == "I"


def _is_sym(r):
    return r["symmetric"]


def _cp(k, n):
    from evorobo.stats.rates import clopper_pearson

    if n == 0:
        return (float("nan"), float("nan"))
    lo, hi = clopper_pearson(k, n)
    return (float(lo), float(hi))


def measure(rows_a, rows_b) -> dict:
    """The sensitivity table's values (each (value, (low, high))) from the noise-0 elite rows."""
    out = {}
    for case, rows in (("A", rows_a), ("B", rows_b)):
        if not rows:
            continue
        out[f"fit_sel_{case}"] = (mean_of("fitness_selected")(rows),
                                  boot(mean_of("fitness_selected"), rows))
        out[f"fit_{case}"] = (mean_of("fitness")(rows), boot(mean_of("fitness"), rows))
        out[f"type_i_{case}"] = (share_of(_is_i)(rows), boot(share_of(_is_i), rows))
        out[f"incidence_{case}"] = (share_of(_is_sym)(rows), boot(share_of(_is_sym), rows))
        sym = [r for r in rows if r["symmetric"] and r["theta_cpa"] is not None]
        k = sum(abs(r["theta_cpa"]) <= 10 for r in sym)
        out[f"within10_{case}"] = (within10(rows), _cp(k, len(sym)), len(sym))
        one_run = len({r["run"] for r in sym}) < 2  # resampling runs gives no interval
        out[f"corr_{case}"] = (corr_theta(rows), (float("nan"), float("nan")) if one_run
                               else boot(corr_theta, rows))
        out[f"runs_{case}"] = len({r["run"] for r in rows})
    return out


SENSITIVITY_COLUMNS = (("fit_sel_A", "fitness A as selected"), ("fit_A", "fitness A re-measured"),
                       ("fit_sel_B", "fitness B as selected"), ("fit_B", "fitness B re-measured"),
                       ("type_i_A", "Type I in A"), ("incidence_A", "functional symmetry A"),
                       ("incidence_B", "functional symmetry B"),
                       ("within10_B", "B: theta_cpa within 10 deg"),
                       ("corr_B", "B: corr(theta_cpa, F)"))
PERCENT = {"type_i_A", "incidence_A", "incidence_B", "within10_B"}


def _cell(key, v) -> str:
    if v is None:
        return "not run"
    x, ci = v[0], v[1]
    if x != x:
        return "n/a"
    pct = key in PERCENT
    f = (lambda y: f"{100 * y:.0f}") if pct else (lambda y: f"{y:.3f}" if key.startswith("fit")
                                                  else f"{y:.2f}")
    s = f"{100 * x:.1f} %" if pct else f(x)
    if ci[0] == ci[0]:
        s += f" [{f(ci[0])}, {f(ci[1])}]"
    if key.startswith("within10"):
        s += f" (n={v[2]})"
    return s


def sensitivity_md(rows: dict, chapter: dict, title: str) -> str:
    """rows: variant -> measure() dict (or None); the chapter's row first."""
    ch = {"fit_sel_A": None, "fit_A": chapter["fitness"]["A"], "fit_sel_B": None,
          "fit_B": chapter["fitness"]["B"], "type_i_A": chapter["type_i"]["A"],
          "incidence_A": chapter["incidence"]["A"], "incidence_B": chapter["incidence"]["B"],
          "within10_B": chapter["within_10deg"]["B"], "corr_B": chapter["corr_theta_fitness"]["B"]}
    head = "| variant | runs A/B | " + " | ".join(c for _, c in SENSITIVITY_COLUMNS) + " |"
    L = [title, "", head, "|---|---|" + "---|" * len(SENSITIVITY_COLUMNS)]
    cells = []
    for k, _ in SENSITIVITY_COLUMNS:
        v = ch[k]
        cells.append("–" if v is None else (f"{100 * v:.1f} %" if k in PERCENT else f"{v}"))
    L.append("| chapter (Table 2 fitness: which N it used is not said) | 20/20 | "
             + " | ".join(cells) + " |")
    for name, m in rows.items():
        if not m:
            continue
        runs = f"{m.get('runs_A', 0)}/{m.get('runs_B', 0)}"
        L.append(f"| {name} | {runs} | " + " | ".join(_cell(k, m.get(k))
                                                      for k, _ in SENSITIVITY_COLUMNS) + " |")
    L += ["", "Intervals: 95 %, percentile bootstrap resampling whole runs (elites of one run "
          "are near-copies); theta_cpa within 10 deg: Clopper-Pearson over the symmetric elites. "
          "As selected: the elites' fitness on their final generation's own N trials (biased "
          "low by selection); re-measured: the same genomes on fresh trials without G-P noise."]
    return "\n".join(L) + "\n"


# -- verdicts: evorobo_studies.symmetry.verdicts.analysis (kept importable from here) ------------
from evorobo_studies.symmetry.verdicts.analysis import (  # noqa: E402, F401
    CLAIMS,
    RANDOM_INDEX,
    RULES,
    claim_values,
    verdicts,
    verdicts_md,
)


def finite(x) -> bool:
    """Whether `x` is a finite float."""
    return isinstance(x, float) and math.isfinite(x)
