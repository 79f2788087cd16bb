"""The built wheel installs into a clean virtual environment and works there, as docs/install.md
says (`python -m build --wheel`, then `pip install dist/evorobo-*.whl`).

Design (no network, and short enough for the suite):

- The wheel is built from a copy of the checkout's sources (pyproject.toml, README.md, LICENSE,
  src/) in a temporary folder, with `python -m build --wheel --no-isolation`: the build backend
  (setuptools) comes from the running environment, nothing is downloaded and nothing (build/,
  *.egg-info) is written into the repository.
- A clean venv is made in the temporary folder (`python -m venv --without-pip`) and the wheel is
  installed into it by pip (the running environment's pip, `pip --python VENV/bin/python install
  --no-deps --no-index`), so evorobo's own files come only from the wheel.
- Its dependencies (NumPy, Numba, SciPy, MuJoCo, ...) are not downloaded (minutes): one `.pth`
  file in the clean venv's site-packages names the running interpreter's site-packages (its
  `purelib` and `platlib`). A `.pth` line that is a folder only appends that folder to
  `sys.path`: the `.pth` files inside it are not processed, so the editable install's own
  `__editable__.evorobo-*.pth` (which points at a checkout's src/) is not read, and the clean
  venv's own site-packages comes first on `sys.path` anyway. The tests check it:
  `evorobo.__file__` in the clean venv lies inside the clean venv, never in the repository, and
  `PYTHONPATH` is removed from the environment of every command run there.
- What is checked: the wheel carries every data file of src/evorobo (trails, the report's css and
  js, the players, the studies' and the modular task's JSON) and they are installed; its
  metadata's `Requires-Dist` names pyproject's dependencies and extras, and `pip check` finds
  them satisfied; the venv's `evorobo` script runs `evorobo --version` and `evorobo reproduce
  --quick --only memory` (the quickest honest variant of `reproduce --quick`: one study, the
  ant's trails and player and the report's static files, into a database and a report in the
  temporary folder). The whole `reproduce --quick` (three studies) takes minutes in a fresh
  environment, as the Numba kernels compile there for the first time (the cache lives beside
  the installed sources); one study takes 70-150 s, so that run is marked slow: `make bench`
  runs it, `make test` runs the rest (the install, the data, the metadata, `--version`).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

import pytest
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "evorobo"
PACKAGES = (PKG, ROOT / "src" / "evorobo_studies")  # the engine and the book


def clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["PYTHONNOUSERSITE"] = "1"
    return env


def run(cmd, cwd, timeout=300) -> subprocess.CompletedProcess:
    out = subprocess.run([str(c) for c in cmd], cwd=cwd, env=clean_env(), capture_output=True,
                         text=True, timeout=timeout)
    assert out.returncode == 0, f"{cmd}: exit {out.returncode}\n{out.stdout}\n{out.stderr}"
    return out


def data_files() -> set[str]:
    """Every file of the packages in the checkout that is not Python source (their data)."""
    return {p.relative_to(PKG.parent).as_posix() for pkg in PACKAGES for p in pkg.rglob("*")
            if p.is_file() and p.suffix not in (".py", ".pyc", ".nbi", ".nbc")
            and "__pycache__" not in p.parts}


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> dict:
    tmp = tmp_path_factory.mktemp("wheel")
    tree = tmp / "checkout"
    tree.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, tree / name)
    shutil.copytree(ROOT / "src", tree / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", tmp / "dist",
         tree], cwd=tmp)
    (whl,) = (tmp / "dist").glob("evorobo-*.whl")
    venv = tmp / "venv"
    run([sys.executable, "-m", "venv", "--without-pip", venv], cwd=tmp)
    python = venv / "bin" / "python"
    run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-index",
         "--quiet", whl], cwd=tmp)
    site = Path(run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                    cwd=tmp).stdout.strip())
    here = sysconfig.get_paths()
    deps = dict.fromkeys([here["purelib"], here["platlib"]])  # the same folder, usually
    (site / "_evorobo_test_deps.pth").write_text("".join(f"{d}\n" for d in deps))
    return {"tmp": tmp, "whl": whl, "venv": venv, "python": python, "site": site}


def test_the_installed_package_is_the_wheels_not_the_checkout(wheel):
    out = run([wheel["python"], "-c", "import evorobo; print(evorobo.__file__)"],
              cwd=wheel["tmp"]).stdout.strip()
    where = Path(out).resolve()
    assert where.is_relative_to(wheel["site"].resolve()), where
    assert not where.is_relative_to(ROOT), where
    assert wheel["venv"].resolve() in where.parents
    script = wheel["venv"] / "bin" / "evorobo"
    assert script.read_text().splitlines()[0] == f"#!{wheel['python']}"
    version = run([script, "--version"], cwd=wheel["tmp"]).stdout
    assert tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"] in version


def test_the_wheel_carries_the_package_data(wheel):
    names = set(zipfile.ZipFile(wheel["whl"]).namelist())
    want = data_files()
    # the kinds the code reads at run time, so an empty glob cannot pass unseen
    for part in ("evorobo/data/trails/santafe.txt", "evorobo/report/static/report.css",
                 "evorobo/report/static/replay.js", "evorobo/tasks/ant/player.js",
                 "evorobo/tasks/modular/player.js", "evorobo/tasks/pursuit/player.js",
                 "evorobo_studies/symmetry/data/symmetry_full.json",
                 "evorobo/tasks/modular/data/handbuilt.json"):
        assert part in want
    assert sorted(want - names) == [], "data files missing from the wheel"
    for name in want:
        assert (wheel["site"] / name).is_file(), name


def test_the_installed_wheel_finds_the_books_studies(wheel):
    # from its metadata's entry points (no source tree beside the installed package)
    code = ("from evorobo.studies.registry import studies, source_tree_entry_points; "
            "print(source_tree_entry_points(), [s.slug for s in studies()])")
    out = run([wheel["python"], "-c", code], cwd=wheel["tmp"]).stdout.strip()
    assert out == "{} ['memory', 'symmetry', 'modular', 'jefferson', 'baseline']"


def test_the_wheel_metadata_names_the_dependencies(wheel):
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    code = ("import importlib.metadata as m, json; "
            "print(json.dumps(m.distribution('evorobo').requires))")
    requires = [Requirement(r) for r in json.loads(
        run([wheel["python"], "-c", code], cwd=wheel["tmp"]).stdout)]
    plain = {str(r) for r in requires if r.marker is None}
    assert plain == {str(Requirement(d)) for d in project["dependencies"]}
    extras = {str(r.marker).split('"')[1] for r in requires if r.marker is not None}
    assert extras == set(project["optional-dependencies"])
    # and they are satisfied where the venv finds them (pip's own check, in the clean venv)
    out = run([sys.executable, "-m", "pip", "--python", wheel["python"], "check"],
              cwd=wheel["tmp"])
    assert "No broken requirements" in out.stdout


@pytest.mark.slow  # 70-150 s (the kernels compile afresh in the clean venv): `make bench` runs it
@pytest.mark.timeout(900)
def test_reproduce_quick_runs_from_the_wheel(wheel):
    tmp = wheel["tmp"]
    db, report = tmp / "results" / "evorobo.db", tmp / "report"
    out = run([wheel["venv"] / "bin" / "evorobo", "reproduce", "--quick", "--only", "memory",
               "--db", db, "--out", report], cwd=tmp, timeout=850)
    assert "FSM-10" in out.stdout and "santafe" in out.stdout, out.stdout[-2000:]
    assert "memory: done" in out.stderr and "report:" in out.stderr, out.stderr[-2000:]
    assert db.is_file() and (report / "index.html").is_file()
    assert (report / "study-memory.html").is_file()
    # the report's static files came from the installed package data
    css = (wheel["site"] / "evorobo" / "report" / "static" / "report.css").read_text()
    assert (report / "static" / "report.css").read_text() == css
