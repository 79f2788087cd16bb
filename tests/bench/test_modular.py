"""`evorobo bench modular`: bad options are one line and exit status 2 before any episode."""

import pytest

from evorobo.cli import main


@pytest.mark.parametrize("args,key", [
    (["--modules", "50"], "--modules"),
    (["--modules", "1"], "--modules"),
    (["--duration", "0"], "--duration"),
    (["--duration", "nan"], "--duration"),
    (["--repeats", "0"], "--repeats"),
])
def test_bad_options_are_one_line(capsys, args, key):
    assert main(["bench", "modular", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("evorobo: error:") and key in err and "\n" not in err


def test_profile_text_names_each_body():
    from evorobo.bench.cli import profile_text

    row = {"modules": 4, "task": "plane", "timestep": 0.002, "us_per_step": 10.0,
           "us_per_step_no_contacts": 5.0, "contact_share": 0.5,
           "us_per_step_no_constraints": 4.0, "contacts_per_step": 3.0,
           "solver_iterations_per_step": 2.0, "stage_shares": {"collision": 0.4},
           "by_timestep": {"0.002": {"episode_ms": 50.0}}}
    text = profile_text({"plane-4": row, "load": 0.1})
    assert text.splitlines()[0] == "plane-4: 4 modules, plane, step 2 ms"
    assert "collision 40 %" in text and "2 ms: 50 ms an episode" in text
