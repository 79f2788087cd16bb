"""The docs' snippets on ask/tell, parallel generations and operators of one's own run as
written: docs/architecture.md's `# run:` blocks, and docs/tutorial.md's sections 10-12 from an
empty folder (the files beside the tutorial's reach task)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

import evorobo
from evorobo.tasks import resolve
from tests.helpers_docs import tutorial_files, write_tutorial_files

ROOT = Path(__file__).resolve().parents[1]
ARCH = ROOT / "docs" / "architecture.md"


def run_blocks() -> dict[str, str]:
    out = {}
    for m in re.finditer(r"^```python\n# run: (\S+)\n(.*?)^```", ARCH.read_text(), re.S | re.M):
        out[m.group(1)] = m.group(2)
    return out


@pytest.fixture
def clean():
    path, before = list(sys.path), set(sys.modules)
    yield
    sys.path[:] = path
    for name in set(sys.modules) - before:
        if name in ("my_ops", "reach", "reach_asktell", "run_reach_parallel"):
            del sys.modules[name]
    resolve._PROBLEMS.clear()


def test_architecture_has_the_three_snippets():
    assert set(run_blocks()) == {"architecture-operators", "architecture-parallel",
                                 "architecture-asktell"}


@pytest.mark.parametrize("name", sorted(run_blocks()))
@pytest.mark.timeout(180)
def test_architecture_snippet_runs(name, clean):
    exec(compile(run_blocks()[name], f"{ARCH}:{name}", "exec"), {"__name__": "__snippet__"})


@pytest.mark.timeout(240)
def test_tutorial_ask_tell_parallel_and_operators(tmp_path, monkeypatch, clean):
    files = tutorial_files()
    assert {"reach_asktell.py", "run_reach_parallel.py", "my_ops.py", "reach_ops.toml"} <= set(
        files)
    write_tutorial_files(files, tmp_path)
    monkeypatch.chdir(tmp_path)
    # ask/tell, as written (three runs scored in the script), then run again: all resumed
    out = subprocess.run([sys.executable, "reach_asktell.py"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=200)
    assert out.returncode == 0, out.stderr
    assert len(re.findall(r"^run \d: best ", out.stdout, re.M)) == 3
    assert (tmp_path / "report-outside" / "index.html").exists()
    again = subprocess.run([sys.executable, "reach_asktell.py"], cwd=tmp_path,
                           capture_output=True, text=True, timeout=200)
    assert again.returncode == 0 and "best" not in again.stdout
    # the same experiment from `evorobo run`: the same results as the script told
    config = evorobo.load_config("reach.toml", ["experiment.name=reach-outside",
                                                "experiment.runs=3"])
    evorobo.run_experiment(config, tmp_path / "inside.db", quiet=True)
    with evorobo.Store(tmp_path / "results" / "outside.db") as a, \
            evorobo.Store(tmp_path / "inside.db") as b:
        assert a.generations().equals(b.generations())
    # two evaluation workers, as written: the same runs as one
    out = subprocess.run([sys.executable, "run_reach_parallel.py"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=200)
    assert out.returncode == 0, out.stderr
    config = evorobo.load_config("reach.toml", ["experiment.runs=2"])
    evorobo.run_experiment(config, tmp_path / "serial.db", quiet=True)
    with evorobo.Store(tmp_path / "results" / "reach-parallel.db") as a, \
            evorobo.Store(tmp_path / "serial.db") as b:
        assert a.generations().equals(b.generations()) and a.elites().equals(b.elites())
    # operators of one's own and (mu + lambda), from the config
    config = evorobo.load_config("reach_ops.toml")
    assert config["evolution"]["selection"] == "my_ops:best_half"
    evorobo.run_experiment(config, tmp_path / "ops.db", quiet=True)
    with evorobo.Store(tmp_path / "ops.db") as s:
        gens = s.generations()
    bests = gens[gens["run"] == 0]["best"].tolist()
    assert all(b2 <= b1 for b1, b2 in zip(bests, bests[1:]))  # plus: never worse
    bad = (tmp_path / "reach_ops.toml").read_text().replace("my_ops:nudge", "my_ops:nudges")
    (tmp_path / "bad.toml").write_text(bad)
    with pytest.raises(evorobo.UserError, match=r"^evolution\.mutation_op: module 'my_ops' has "
                                                r"no 'nudges'"):
        evorobo.load_config("bad.toml")
