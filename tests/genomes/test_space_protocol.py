"""The genome-space protocol declares every member the loop uses: what `evorobo.evolve` calls on
a space (`GenomeSpace`), and the optional members it looks up with `getattr` or `hasattr` on a
space (`OptionalSpace`) and on the children a space returns (`VariedPopulation`)."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

from evorobo.genomes import space as protocol
from evorobo.genomes.gp_space import GPSpace

EVOLVE = Path(protocol.__file__).resolve().parents[1] / "evolve"
SPACE_NAMES = {"space"}  # what the loop calls a space (`space = problem.space`)
CHILD_NAMES = {"kids"}  # ... and the children a space returns


def members(cls) -> set[str]:
    return {n for n in vars(cls) if not n.startswith("_")} | set(
        getattr(cls, "__annotations__", {}))


def uses(path: Path) -> tuple[set[str], set[tuple[str, str]]]:
    """(members called on a space as `space.x` / `self.space.x` / `problem.space.x`, names looked
    up as `getattr(obj, "x", ...)` or `hasattr(obj, "x")` with obj a space or the children)."""
    called, probed = set(), set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Attribute):
            v = node.value
            if (isinstance(v, ast.Name) and v.id in SPACE_NAMES) or (
                    isinstance(v, ast.Attribute) and v.attr == "space"):
                called.add(node.attr)
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
              and node.func.id in ("getattr", "hasattr") and len(node.args) >= 2
              and isinstance(node.args[0], ast.Name)
              and node.args[0].id in SPACE_NAMES | CHILD_NAMES
              and isinstance(node.args[1], ast.Constant)):
            probed.add((node.args[0].id, node.args[1].value))
    return called, probed


def test_the_loop_uses_only_declared_members():
    required = members(protocol.GenomeSpace)
    optional_space, optional_pop = members(protocol.OptionalSpace), members(
        protocol.VariedPopulation)
    called, probed = set(), set()
    for path in [EVOLVE / "loop.py", EVOLVE / "evaluation.py", EVOLVE / "problem.py"]:
        c, p = uses(path)
        called |= c
        probed |= p
    assert {"take", "vary_ops", "concat"} <= called  # the scan sees the loop's calls
    assert called - required - optional_space == set()
    space_probes = {n for o, n in probed if o in SPACE_NAMES}
    child_probes = {n for o, n in probed if o in CHILD_NAMES}
    assert space_probes == set(protocol.OPTIONAL_SPACE) == optional_space
    assert child_probes == set(protocol.OPTIONAL_POPULATION) == optional_pop


def test_every_member_is_documented():
    for cls in (protocol.GenomeSpace, protocol.OptionalSpace):
        for name in members(cls):
            assert inspect.getdoc(getattr(cls, name)), f"{cls.__name__}.{name}"
    source = inspect.getsource(protocol.VariedPopulation)
    for name in protocol.OPTIONAL_POPULATION:
        assert f"{name}: np.ndarray | None\n" in source


def test_gp_space_provides_the_optional_members_as_declared():
    for name in protocol.OPTIONAL_SPACE:
        want = list(inspect.signature(getattr(protocol.OptionalSpace, name)).parameters)
        assert list(inspect.signature(getattr(GPSpace, name)).parameters) == want
