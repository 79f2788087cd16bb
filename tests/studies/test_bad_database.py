"""Every study, asked to analyse a file that is not a database: one line, exit 2, nothing
written (no output folder either)."""

import pytest


@pytest.mark.parametrize("study,analyse", [("symmetry", "--analyse-only"),
                                           ("memory", "--analyse-only"),
                                           ("modular", "--analyse"),
                                           ("jefferson", "--analyse")])
def test_a_database_that_is_not_one_leaves_nothing(tmp_path, capsys, study, analyse):
    """Analysing a file that is not a database: one line, exit 2, no output folder made."""
    from evorobo.cli import main

    db = tmp_path / "bad.db"
    db.write_bytes(b"not a database at all")
    out = tmp_path / "out"
    assert main(["study", study, "--quick", analyse, "--db", str(db), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("evorobo: error:") and "\n" not in err, err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["bad.db"]
