"""`evorobo config show`: every key with default, range and help; docs/config-keys.md is its
`--all` output."""

import dataclasses
import sys
from pathlib import Path

import pytest

from evorobo.cli import main
from evorobo.config import describe, key_table, param
from evorobo.tasks.cli import reference
from evorobo.tasks.registry import load_task

ROOT = Path(__file__).resolve().parents[1]


def test_docs_page_is_the_generators_output():
    page = (ROOT / "docs" / "config-keys.md").read_text()
    assert page == reference(), "regenerate: evorobo config show --all > docs/config-keys.md"


@pytest.mark.parametrize("kind", ["ant", "pursuit", "modular"])
def test_show_a_task_lists_every_key(kind, capsys):
    assert main(["config", "show", kind]) == 0
    out = capsys.readouterr().out
    task = load_task(kind)
    for cls in [task.TaskConfig, *task.GENOME_KINDS.values()]:
        for f in dataclasses.fields(cls):
            assert f"| `{f.name}` |" in out, (kind, f.name)
    assert f'[task] kind = "{kind}"' in out


def test_rows_carry_default_range_and_help():
    @dataclasses.dataclass(frozen=True)
    class C:
        n: int = param(3, min=1, max=9, help="how many")
        r: float = param(0.5, min=0.0, min_open=True, max=1.0)
        s: str = param("a", choices=("a", "b"))
        o: float | None = param(None, min=0.0)

    rows = {r["key"]: r for r in describe(C)}
    assert rows["n"] == {"key": "n", "type": "int", "default": "3", "range": "[1, 9]",
                         "help": "how many"}
    assert rows["r"]["range"] == "(0, 1]" and rows["s"]["range"] == "one of a, b"
    assert rows["s"]["default"] == '"a"' and rows["o"]["default"] == "none"
    assert rows["o"]["type"] == "float or none" and rows["o"]["range"] == ">= 0"
    assert key_table(C).splitlines()[2] == "| `n` | int | `3` | [1, 9] | how many |"


def test_show_genome_section_and_own_task(tmp_path, monkeypatch, capsys):
    assert main(["config", "show", "vector"]) == 0
    assert "| `length` | int | `6` |" in capsys.readouterr().out
    assert main(["config", "show", "evolution"]) == 0
    assert "| `population` | int | `500` | [2, 10000000] |" in capsys.readouterr().out
    monkeypatch.syspath_prepend(str(ROOT / "examples"))
    try:
        assert main(["config", "show", "symreg"]) == 0
        out = capsys.readouterr().out
        assert '[genome] kind = "gp"' in out and "| `max_depth` | int | `8` |" in out
        assert "minimised" in out
    finally:
        sys.modules.pop("symreg", None)


def test_bad_use_is_one_line_exit_2(capsys):
    assert main(["config", "show", "no_such_kind_xyz"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("evorobo: error: config show: unknown KIND 'no_such_kind_xyz' "
                          "(sections: experiment, evolution; genome kinds: gp, fsm, vector; "
                          "tasks: ant, external, modular, pursuit") and err.count("\n") == 1
    assert main(["config", "show", "nosuchpkg_xyz.mod"]) == 2
    assert "task.kind: unknown task 'nosuchpkg_xyz.mod'" in capsys.readouterr().err
    assert main(["config", "show", "messy"]) == 0
    assert "| `max_genes` |" in capsys.readouterr().out
    assert main(["config", "show"]) == 2
    assert "give a KIND or --all" in capsys.readouterr().err
