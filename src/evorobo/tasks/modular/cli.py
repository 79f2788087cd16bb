"""`evorobo bench modular` (the study itself is `evorobo study modular`, via studies/cli.py)."""

from __future__ import annotations

from evorobo.options import dumps


def register(commands, bench, study) -> None:
    p = bench.add_parser("modular", help="cube-module robots: evorobo's episodes vs bare MuJoCo")
    from evorobo import options

    options.add_json(p, "the default is a table")
    p.add_argument("--modules", type=int, default=8)
    p.add_argument("--duration", type=float, default=10.0, help="episode length (s)")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--profile", action="store_true",
                   help="where an episode's time goes instead: contacts, solver, stage timers, "
                        "the time step (a plane and a stairs body)")
    p.set_defaults(func=_bench)


def _bench(args) -> int:
    from evorobo.errors import UserError

    if not 2 <= args.modules <= 20:
        raise UserError("--modules: must be in 2..20")
    if not 0 < args.duration <= 600 or args.repeats < 1:
        raise UserError("--duration must be in (0, 600] and --repeats >= 1")
    if args.profile:
        from evorobo.tasks.modular.bench import run_profile

        res = run_profile(args.repeats)
        if args.json:
            print(dumps(res, indent=1))
        else:
            print(profile_text(res))
        return 0
    from evorobo.tasks.modular.bench import run_bench

    res = run_bench(args.modules, args.duration, args.repeats)
    if args.json:
        print(dumps(res, indent=1))
    else:
        for k, v in res.items():
            print(f"{k:36s} {v:.4g}" if isinstance(v, float) else f"{k:36s} {v}")
    return 0


def profile_text(res: dict) -> str:
    out = []
    for name, r in res.items():
        if not isinstance(r, dict) or "us_per_step" not in r:
            continue
        out.append(f"{name}: {r['modules']} modules, {r['task']}, step {r['timestep'] * 1e3:g} ms")
        out.append(f"  us per step {r['us_per_step']:.2f}; without contacts "
                   f"{r['us_per_step_no_contacts']:.2f} (contacts: {100 * r['contact_share']:.0f} "
                   f"%); without the constraint solver {r['us_per_step_no_constraints']:.2f}")
        out.append(f"  contacts per step {r['contacts_per_step']:.1f}, solver iterations "
                   f"{r['solver_iterations_per_step']:.2f}")
        out.append("  stage shares: " + ", ".join(
            f"{k} {100 * v:.0f} %" for k, v in r["stage_shares"].items()))
        out.append("  by time step: " + ", ".join(
            f"{float(dt) * 1e3:g} ms: {v['episode_ms']:.0f} ms an episode"
            for dt, v in r["by_timestep"].items()))
    return "\n".join(out)
