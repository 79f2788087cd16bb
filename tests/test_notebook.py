"""examples/own-task.ipynb (a task of one's own, runs into a store, the report, a figure from the
store through pandas) is stored without outputs and runs from top to bottom with nbclient.

The kernel is this interpreter: a kernelspec `evorobo-test` whose argv is `sys.executable -m
ipykernel_launcher`, in a temporary JUPYTER_PATH (nothing is installed into the user's Jupyter);
it inherits this process's environment (PYTHONPATH included), so it runs the code under test.
The Jupyter runtime and IPython folders and TMPDIR are temporary too."""

from __future__ import annotations

import base64
import json
import math
import re
import sys
import types
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

import evorobo

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "examples" / "own-task.ipynb"


def code_cells(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


def test_the_notebook_is_stored_without_outputs():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    assert len(code_cells(nb)) >= 4
    for cell in code_cells(nb):
        assert cell.outputs == [] and cell.execution_count is None, cell.source[:60]


def text_of(cell) -> str:
    out = []
    for o in cell.outputs:
        if o.output_type == "stream":
            out.append(o.text)
        elif o.output_type in ("execute_result", "display_data") and "text/plain" in o.data:
            out.append(o.data["text/plain"])
    return "\n".join(out)


def numbers(line: str) -> list[float]:
    return [float(x) for x in re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", line)]


@pytest.mark.timeout(180)
def test_the_notebook_runs_and_shows_its_results(tmp_path, monkeypatch):
    spec = tmp_path / "jupyter" / "kernels" / "evorobo-test"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "evorobo test", "language": "python"}))
    for var, sub in (("JUPYTER_PATH", "jupyter"), ("JUPYTER_RUNTIME_DIR", "runtime"),
                     ("IPYTHONDIR", "ipython"), ("TMPDIR", "tmp")):
        (tmp_path / sub).mkdir(exist_ok=True)
        monkeypatch.setenv(var, str(tmp_path / sub))
    monkeypatch.delenv("MPLBACKEND", raising=False)  # the kernel's inline backend draws figures
    nb = nbformat.read(NOTEBOOK, as_version=4)
    NotebookClient(nb, kernel_name="evorobo-test", timeout=150,
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    cells = code_cells(nb)
    for cell in cells:
        assert all(o.output_type != "error" for o in cell.outputs), cell.source[:60]
        assert "Traceback" not in text_of(cell)
    # the task: the fitness the kernel printed is the function's own
    space: dict = {}
    exec(compile(cells[0].source, "cell-0", "exec"), space)
    assert text_of(cells[0]) == repr((space["distance_left"]([1.0, 0.5]),
                                      space["distance_left"]([10.0, 6.0])))
    # the runs table: three runs done, their final bests
    runs = text_of(cells[1])
    assert runs.count("done") == 3
    # the report
    report = text_of(cells[2])
    assert "index.html exists: True" in report and numbers(report)[0] >= 2
    # the figure, and the numbers under it
    figure = cells[3]
    pngs = [o.data["image/png"] for o in figure.outputs if "image/png" in o.get("data", {})]
    assert len(pngs) == 1
    png = base64.b64decode(pngs[0])
    assert png.startswith(b"\x89PNG") and len(png) > 10_000
    lines = dict(line.split(":", 1) for line in text_of(figure).splitlines() if ":" in line)
    start, end = numbers(lines["best at generation 0"]), numbers(lines["best at the end"])
    assert len(start) == len(end) == 3
    assert all(math.isfinite(e) and 0 <= e <= s for s, e in zip(start, end))
    assert any(e < s for s, e in zip(start, end))  # evolution improved at least one run
    # the same config and seed, run here: the same bests as the kernel's (its task is the
    # notebook's own first cell, as a module of its own)
    mod = types.ModuleType("own_task_notebook")
    monkeypatch.setitem(sys.modules, mod.__name__, mod)
    exec(compile(cells[0].source, "cell-0", "exec"), mod.__dict__)
    db = tmp_path / "here.db"
    evorobo.run_experiment({
        "experiment": {"name": "reach", "runs": 3, "seed": 1}, "task": {"kind": mod.task},
        "evolution": {"population": 30, "generations": 15}}, db, quiet=True)
    with evorobo.Store(db, readonly=True) as store:
        here = store.generations("reach").pivot(index="generation", columns="run",
                                                values="best")
    assert lines["best at generation 0"].strip() == ", ".join(f"{v:.4g}" for v in here.iloc[0])
    assert lines["best at the end"].strip() == ", ".join(
        f"{v:.4g}" for v in here.cummin().iloc[-1])
    # the temporary folder was removed by the last cell
    assert list((tmp_path / "tmp").glob("evorobo-notebook-*")) == []
