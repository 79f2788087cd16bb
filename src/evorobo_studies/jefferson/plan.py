"""The Jefferson study's one experiment: the preset with the command's options as overrides
(which also name the experiment)."""

from __future__ import annotations

import argparse

from evorobo_studies.jefferson.presets import FULL, OPTIONS, QUICK, SEED, TRUNCATION_RATIO


def overrides(args: argparse.Namespace) -> list[str]:
    """The `section.key=value` overrides the options make (they also name the experiment).
    `--selection truncation` brings its ratio (`--truncation-ratio`, else TRUNCATION_RATIO);
    a ratio without truncation is an error."""
    from evorobo.errors import UserError

    out = []
    truncation = getattr(args, "selection", None) == "truncation"
    ratio = getattr(args, "truncation_ratio", None)
    if ratio is not None and not truncation:
        raise UserError("--truncation-ratio: only with --selection truncation")
    for opt, key in OPTIONS.items():
        v = getattr(args, opt, None)
        if opt == "truncation_ratio" and truncation and v is None:
            v = TRUNCATION_RATIO
        if v is None:
            continue
        if opt == "selection" and v == "proportional":
            v = "roulette"
        if opt == "crossover":  # every child not crossed is mutated (the classic GA)
            out += [f"{key}={float(v)!r}", f"evolution.mutation={round(1.0 - float(v), 12)!r}"]
            continue
        out.append(f"{key}={v}")
    if args.no_stop:
        out.append("evolution.stop_at_success=false")
    if args.seed != SEED:
        out.append(f"experiment.seed={args.seed}")
    return out + list(args.set)


def raw_config(quick: bool, sets: list[str]) -> dict:
    """The study's experiment: the preset, then `sets` (its name records them)."""
    from evorobo.config import apply_overrides

    cfg = {"experiment": {"name": "jefferson-quick" if quick else "jefferson", "seed": SEED,
                          "runs": 1,
                          "description": "Jefferson et al. (1991): bit-string FSM ants"},
           **{k: dict(v) for k, v in FULL.items()}}
    if quick:
        cfg["evolution"].update(QUICK)
    if sets:
        cfg = apply_overrides(cfg, sets)
        cfg["experiment"]["name"] += "-" + "-".join(s.replace(" ", "") for s in sets)
    return cfg


def config(args: argparse.Namespace) -> dict:
    """The resolved config of the options (a bad value: a one-line UserError)."""
    from evorobo.errors import UserError
    from evorobo.tasks.resolve import resolve_config

    try:
        sets = overrides(args)
        return resolve_config(raw_config(args.quick, sets))
    except UserError as exc:
        flags = {v: k for k, v in OPTIONS.items()}
        key = str(exc).split(":", 1)[0]
        flag = flags.get(key)
        if flag is not None and getattr(args, flag, None) is not None:
            raise UserError(f"--{flag.replace('_', '-')}: {exc}") from None
        raise
