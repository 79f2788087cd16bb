"""The readings never tried in the symmetry study: `[task]` keys recorded only off
their defaults, the study variants' names and configs, the landscape's options (the one model
option table) and its stored summary."""

import json

import pytest

from evorobo.errors import UserError
from evorobo.runs.encoding import config_hash
from evorobo.tasks.resolve import resolve_config
from evorobo_studies import symmetry
from evorobo_studies.symmetry.landscape import analysis as ls
from evorobo_studies.symmetry.search import analysis as ss
from evorobo_studies.symmetry.variants import analysis as sv

NEW_KEYS = {"arc_inner", "target_drive", "sensor_detect", "sensor_range", "sensor_clip_deg"}


def _spec(params, case="A", noise=0):
    return next(s for s in symmetry.make_specs(params, "symmetry")
                if s["case"] == case and s["noise"] == noise)


def test_reading_keys_are_omitted_at_their_defaults():
    spec = _spec(symmetry.FULL, "B")
    cfg = resolve_config(spec["config"])
    assert not NEW_KEYS & set(cfg["task"])
    explicit = {**spec["config"], "task": {
        **spec["config"]["task"], "arc_inner": 0.5, "target_drive": 0.0,
        "sensor_detect": "centre", "sensor_range": "none", "sensor_clip_deg": 3.0}}
    assert resolve_config(explicit) == cfg and config_hash(resolve_config(explicit)) == \
        config_hash(cfg)
    read = {**spec["config"], "task": {**spec["config"]["task"], "turn": "arc",
                                       "arc_inner": 0.25, "target_drive": 1.0,
                                       "sensor_detect": "disc", "sensor_range": 1.0,
                                       "sensor_sd_deg": 3.0}}
    rc = resolve_config(read)
    assert {k: rc["task"][k] for k in ("turn", "arc_inner", "target_drive", "sensor_detect",
                                       "sensor_range", "sensor_sd_deg")} == {
        "turn": "arc", "arc_inner": 0.25, "target_drive": 1.0, "sensor_detect": "disc",
        "sensor_range": 1.0, "sensor_sd_deg": 3.0}
    arena = symmetry.stored_task(rc).arena()
    assert (arena.turn, arena.arc_inner, arena.target_drive, arena.sensor_detect,
            arena.sensor_range, arena.sensor_sd_deg) == ("arc", 0.25, 1.0, "disc", 1.0, 3.0)
    assert symmetry.stored_task(cfg).arena().readings() == {}


@pytest.mark.parametrize("task,msg", [
    ({"arc_inner": 0.3}, "task.arc_inner: applies only when task.turn is arc"),
    ({"target": "heading-walk", "target_drive": 1.0}, "task.target_drive: applies to the two"),
    ({"sensor_detect": "edge"}, "task.sensor_detect: must be one of centre, disc"),
    ({"sensor_range": 0.0}, "task.sensor_range: must be > 0"),
    ({"turn": "arc", "arc_inner": 1.0}, "task.arc_inner: must be < 1"),
    ({"sensor_sd_deg": 100.0}, "task.sensor_sd_deg: must be <= 90"),
])
def test_bad_reading_keys_name_the_key(task, msg):
    spec = _spec(symmetry.FULL)
    with pytest.raises(UserError, match=msg.replace(".", r"\.")):
        resolve_config({**spec["config"], "task": {**spec["config"]["task"], **task}})


WANT = {  # variant -> (experiment name suffix, resolved [task] keys it sets)
    "target-drive": ("-tdrive100", {"target_drive": 1.0}),
    "sd3": ("-sd3", {"sensor_sd_deg": 3.0}),
    "sd5": ("-sd5", {"sensor_sd_deg": 5.0}),
    "disc": ("-disc", {"sensor_detect": "disc"}),
    "range1": ("-range1", {"sensor_range": 1.0}),
    "arc50": ("-arc50", {"turn": "arc"}),  # arc_inner 0.5 is its default: omitted
    "pivot": ("-pivot", {"turn": "pivot"}),
    "back50": ("-back50", {"backward_speed": 0.5}),
    "brake": ("-brake", {"stop": "brake"}),
    "pivot-back50": ("-pivot-back50", {"turn": "pivot", "backward_speed": 0.5}),
}


def test_model_reading_variants_names_and_configs():
    base = {(s["case"], s["noise"]): s for s in symmetry.make_specs(symmetry.FULL, "symmetry")}
    base_hash = config_hash(resolve_config(base[("B", 0)]["config"]))
    assert set(WANT) == set(sv.MODEL_READINGS) and set(WANT) <= set(sv.VARIANTS)
    assert set(WANT) <= set(sv.parse_variants("all"))
    seen = set()
    for name, (suffix, keys) in WANT.items():
        p = sv.variant_params(symmetry.FULL, name)
        assert p.variant == name and p.population == 300 and p.trials == 2
        for (case, noise), b in base.items():
            spec = _spec(p, case, noise)
            assert spec["name"] == b["name"] + suffix
            seen.add(spec["name"])
        cfg = resolve_config(_spec(p, "B")["config"])
        for k, v in keys.items():
            assert cfg["task"][k] == v, (name, k)
        assert not (NEW_KEYS | {"turn", "backward_speed", "stop"}) - set(keys) & set(cfg["task"])
        assert config_hash(cfg) != base_hash
        assert symmetry.stored_task(cfg).arena().pack() is not None  # the arena builds
    assert len(seen) == len(WANT) * len(base)  # every variant's experiments are its own
    # the model readings do not leak into the next variant
    assert sv.variant_params(sv.variant_params(symmetry.FULL, "sd3"), "n5").model == ()
    # the baseline and the older variants keep their names
    assert _spec(symmetry.FULL)["name"] == "symmetry-A-noise000-p300g300n2c80e3"
    assert _spec(sv.variant_params(symmetry.FULL, "old-model"))["name"] == \
        "symmetry-A-noise000-p300g300n2c80e3-axis-heading-target-walk"
    with pytest.raises(ValueError, match="without a name tag"):
        sv.model_tags((("tau", 0.2),))


def test_landscape_readings_and_their_options():
    assert sv.landscape_options("pivot-back50") == ["--turn", "pivot", "--backward-speed", "0.5"]
    assert sv.landscape_options("old-model") == ["--sensor-axis", "heading", "--target",
                                                 "heading-walk"]
    assert sv.landscape_options("arc50") == ["--turn", "arc", "--arc-inner", "0.5"]
    for name in sv.LANDSCAPE_READINGS:
        assert name in ss.READINGS  # its landscape folder can be stored


def _tiny(monkeypatch):
    real = ls.landscape
    tiny = ls.Budget(samples=2, sample_trials=1, screen_evals=4, screen_starts=1,
                     screen_trials=1, refine_top=1, refine_samples=4, refine_evals=8,
                     refine_trials=1, restarts=0, select_trials=1, validate_trials=2,
                     classify_trials=1)
    monkeypatch.setattr(ls, "landscape", lambda arena, budget, progress: real(
        arena.with_(t_min=5.0, t_max=5.0), tiny, progress))


@pytest.mark.parametrize("name", ["pivot-back50", "disc", "target-drive"])
def test_the_landscape_takes_each_reading_and_stores_it(tmp_path, capsys, monkeypatch, name):
    from evorobo.cli import main

    _tiny(monkeypatch)
    out = tmp_path / name
    assert main(["pursuit", "landscape", "--case", "B", *sv.landscape_options(name), "--out",
                 str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "Target's mean speed: B " in printed
    res = json.loads((out / "landscape_B.json").read_text())
    for k, v in sv.LANDSCAPE_READINGS[name][0].items():
        assert res["model"].get(k, sv.MODEL_DEFAULTS.get(k)) == v, k
    assert 0 < res["target_speed"]["mean_speed"] <= 0.2
    stored = ss.store([str(out)])["readings"][name]["cases"]["B"]
    assert stored["target_speed"]["mean_speed"] == pytest.approx(
        res["target_speed"]["mean_speed"], abs=1e-5)  # rounded to 5 places
    # a folder named after another reading is refused
    wrong = tmp_path / ("sd3" if name != "sd3" else "disc")
    out.rename(wrong)
    with pytest.raises(UserError, match="was run under"):
        ss.store([str(wrong)])


@pytest.mark.parametrize("args,msg", [
    (["--turn", "arc", "--arc-inner", "1"], "--arc-inner: must be < 1"),
    (["--arc-inner", "0.3"], "--arc-inner: applies only when --turn is arc"),
    (["--target-drive", "2"], "--target-drive: must be <= 1"),
    (["--target", "heading-walk", "--target-drive", "1"], "--target-drive: applies to"),
    (["--sensor-detect", "edge"], "--sensor-detect: must be one of centre, disc"),
    (["--sensor-range", "-1"], "--sensor-range: must be > 0"),
    (["--sensor-sd-deg", "nan"], "--sensor-sd-deg: expected a finite number"),
    (["--sensor-clip-deg", "91"], "--sensor-clip-deg: must be <= 90"),
])
def test_landscape_reading_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, args,
                                                                         msg):
    from evorobo.cli import main

    out = tmp_path / "out"
    try:
        code = main(["pursuit", "landscape", *args, "--out", str(out)])
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and msg in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_the_readings_table(tmp_path, capsys):
    from evorobo_studies.symmetry.readings import analysis as rd

    def e(f, ty, rank):
        return {"fitness": f, "ci": [f - 0.01, f + 0.01], "type": ty, "table": {},
                "morph": [0] * 6, "bias_deg": -100.0 if ty == "I" else None,
                "theta_cpa": 3.0 if ty == "II" else None, "rank": rank}

    res = {"case": "B", "model": {"case": "B", "sensor_axis": "radial", "target": "two-wheeled",
                                  "integrator": "exact", "dt": 0.05, "turn": "spin",
                                  "backward_speed": 1.0, "stop": "coast", "sensor_sd_deg": 3.0},
           "classes": 335, "tables_total": 625, "budget": {"validate_trials": 200},
           "seconds": 12.5, "optimum": e(0.1, "II", 0),
           "class_optima": {"II": e(0.1, "II", 0), "I": e(0.3, "I", 29)}, "tables": [],
           "chapter_robot": {"tree": "t", "table": {}, "free": e(0.11, "II", 0),
                             "constrained": {**e(0.12, "II", 0), "constraint": "c"}}}
    d = tmp_path / "sd3"
    d.mkdir()
    (d / "landscape_B.json").write_text(json.dumps(res))
    stored = ss.store([str(d)])
    r = rd.rows(stored)[0]
    assert (r["reading"], r["case"], r["type_ii_rank"]) == ("sd3", "B", 1)
    # a landscape without the target's speed gets it measured under its model
    assert 0.09 < r["target_speed"] < 0.12 and r["target_top"] == 0.2
    md = rd.readings_md(stored)
    assert "| sd3 | B |" in md and "rank 1" in md and "(+20 %)" in md
    assert rd.main([str(d)]) == 0 and "| sd3 | B |" in capsys.readouterr().out
    assert rd.main([]) == 2
    assert rd.main([str(tmp_path)]) == 2 and "named after a reading" in capsys.readouterr().err


@pytest.mark.parametrize("model", [{}, {"sensor_detect": "disc"}, {"sensor_range": 0.6},
                                   {"sensor_detect": "disc", "sensor_range": 0.5}])
def test_the_analysis_geometry_reads_as_the_kernel(model):
    # the state-action space of the analysis (robot.sensor_states under robot.sensing(arena))
    # is what the kernel reads, at random target places, without recognition error
    import numpy as np

    from evorobo.tasks.pursuit import kernel
    from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW, Arena
    from evorobo_studies.symmetry.analysis import robot

    arena = Arena("B", sensor_sd_deg=0.0, **model)
    assert robot.sensing(arena) == ({"disc": 0.06} if "sensor_detect" in model else {}) | (
        {"sensor_range": model["sensor_range"]} if "sensor_range" in model else {})
    P = arena.pack()
    rng = np.random.default_rng(5)
    differ = 0
    for _ in range(30):
        m = rng.uniform(MORPH_LOW, MORPH_HIGH)
        x, y = rng.uniform(-1, 1.5, 60), rng.uniform(-1.2, 1.2, 60)
        s_l, s_r = robot.sensor_states(m, x, y, **robot.sensing(arena))
        for i in range(len(x)):
            state = np.zeros(kernel.STATE_SIZE)
            state[5], state[6] = x[i], y[i]
            got = kernel.sense(state, np.radians(m), P, np.uint64(1), 0, 0, 0)
            differ += got != (int(s_l[i]), int(s_r[i]))
    assert differ == 0


def test_cross_points_under_disc_detection_are_those_of_the_widened_wedges():
    import math

    import numpy as np

    from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW
    from evorobo_studies.symmetry.analysis import robot

    def line_distance(c, pos, e):  # from point c to the line through pos in direction e
        return abs(math.cos(e) * (c[1] - pos[1]) - math.sin(e) * (c[0] - pos[0]))

    t4 = (2, 3, 0, 1)  # Table 4: 00 TURN_R, 01 MOVE_B, 10 MOVE_F, 11 TURN_L
    rng = np.random.default_rng(2)
    found = 0
    for _ in range(400):
        m = rng.uniform(MORPH_LOW, MORPH_HIGH)
        m[[1, 4]] = np.maximum(m[[1, 4]], 2.0)
        geo = robot.sensor_geometry(m)
        for c in robot.cross_points(t4, m, disc=0.06):
            # it lies 0.06 m from an edge line of each wedge, and that sensor's reading (its
            # disc overlapping the wedge) changes across the line there
            for k, (pos, axis, width) in enumerate(geo):
                e = min((axis + s * width / 2 for s in (-1, 1)),
                        key=lambda e: line_distance((c.x, c.y), pos, e))
                assert line_distance((c.x, c.y), pos, e) == pytest.approx(0.06, abs=1e-9)
                nrm = 1e-6 * np.array([-math.sin(e), math.cos(e)])
                pts = np.array([[c.x, c.y]]) + np.array([nrm, -nrm])
                st = robot.sensor_states(m, pts[:, 0], pts[:, 1], disc=0.06)[k]
                assert st[0] != st[1]
            found += 1
    assert found > 100
    assert robot.sensing(type("A", (), {})()) == {}  # an arena without the readings
    # a range limit leaves no cross point beyond it
    for _ in range(50):
        m = rng.uniform(MORPH_LOW, MORPH_HIGH)
        for c in robot.cross_points(t4, m, sensor_range=0.3):
            assert math.hypot(c.x, c.y) <= 0.3 + robot.SENSOR_RADIUS + 1e-12


def test_the_study_runs_model_reading_variants(tmp_path):
    # the whole pipeline (runs, stored configs, re-measurement, classification under the
    # reading): 2 runs of 8 robots for 1 generation, case B
    from evorobo.runs.store import Store
    from tests.studies.symmetry.variants.test_variants import run_tiny_study, sensitivity_rows

    r = run_tiny_study(tmp_path, "pivot-back50,disc")
    with Store(tmp_path / "v.db", readonly=True) as store:
        exps = store.experiments().set_index("name")["config"].to_dict()
    stem = "symmetry-quick-B-noise000-p8g1n2c80e3"
    assert set(exps) == {f"{stem}-pivot-back50", f"{stem}-disc"}
    assert (exps[f"{stem}-pivot-back50"]["task"]["turn"],
            exps[f"{stem}-pivot-back50"]["task"]["backward_speed"]) == ("pivot", 0.5)
    assert exps[f"{stem}-disc"]["task"]["sensor_detect"] == "disc"
    assert sorted(sensitivity_rows(r.stdout)) == ["| disc", "| pivot-back50"]
