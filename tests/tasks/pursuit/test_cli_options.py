"""The pursuit commands' declared options: cases in either letter case, steps that divide the
sensor period, and the arena they describe."""

import pytest

from evorobo.errors import UserError
from evorobo.tasks.pursuit import cli_options as opt


def test_cases_and_steps():
    assert opt.case_of("b") == "B"
    assert opt.cases_of("a, B", "--cases") == ["A", "B"]
    for bad in ("C", "A,A", "", ","):
        with pytest.raises(UserError, match="--cases: unknown case"):
            opt.cases_of(bad, "--cases")
    assert opt.step("--dt", "0.02") == 0.02
    with pytest.raises(UserError, match="--dt=0.03 must divide"):
        opt.step("--dt", 0.03)


def test_individual_describes_its_arena():
    o = opt.Eval(case="b", tree="STOP", morph="0,0,0,0,0,0", turn="pivot", stop="brake",
                 backward_speed=0.5)
    arena = o.arena()
    assert (arena.case, arena.dt, arena.integrator) == ("B", opt.EXACT_DT, "exact")
    assert (arena.turn, arena.stop, arena.backward_speed) == ("pivot", "brake", 0.5)
    assert opt.Eval(tree="STOP", morph="", dt=0.02).arena().dt == 0.02
    with pytest.raises(UserError, match="--case: unknown case 'C'"):
        opt.Eval(case="C", tree="STOP", morph="").validate()
    with pytest.raises(UserError, match="--dt"):
        opt.Show(tree="STOP", morph="", dt=0.3).validate()
    assert set(opt.Model().arena_keys()) == set(opt.MODEL_NAMES)


def test_every_model_option_reaches_every_command_that_takes_model_options():
    # one table (cli_options.Model): a reading added there is an option of each such command
    from evorobo.cli import build_parser
    from evorobo.cli_hooks import CommandHooks

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    pursuit = CommandHooks(parser._subparsers._group_actions[0], None).subcommands(
        "pursuit").choices
    bench = commands["bench"]._subparsers._group_actions[0].choices
    takers = {name: pursuit[name] for name in ("eval", "show", "classify", "dt-study",
                                                "landscape", "census")}
    takers["bench pursuit"] = bench["pursuit"]
    for name, p in takers.items():
        flags = {s for a in p._actions for s in a.option_strings}
        for field in opt.MODEL_NAMES:
            assert "--" + field.replace("_", "-") in flags, (name, field)
    assert opt.Model().off_default() == {}
    assert opt.Model(turn="pivot", backward_speed=0.5).off_default() == {
        "turn": "pivot", "backward_speed": 0.5}
