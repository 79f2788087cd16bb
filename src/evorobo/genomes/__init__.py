"""Genome representations and their variation operators (see docs/architecture.md).

- `gp`: typed primitive sets and prefix-array trees (parse, print, check).
- `gp_space.GPSpace`: a population of trees, varied by Numba kernels (`gp_ops`).
- `fsm_space.FSMSpace`: Mealy machines; `vector_space.VectorSpace`: bounded real vectors;
  `bits_space.BitsSpace`: packed bit strings (the classic GA).
- `space.draw_ops`: the operator (copy, crossover, mutation) of each offspring.
"""

from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "Primitive": "evorobo.genomes.gp",
    "PrimitiveSet": "evorobo.genomes.gp",
    "FunctionSet": "evorobo.genomes.gp_functions",
    "Program": "evorobo.genomes.gp_functions",
    "function_set": "evorobo.genomes.gp_functions",
    "GPSpace": "evorobo.genomes.gp_space",
    "GPConfig": "evorobo.genomes.gp_space",
    "GPPop": "evorobo.genomes.gp_space",
    "FSMSpace": "evorobo.genomes.fsm_space",
    "FSMConfig": "evorobo.genomes.fsm_space",
    "FSMPop": "evorobo.genomes.fsm_space",
    "VectorSpace": "evorobo.genomes.vector_space",
    "VectorConfig": "evorobo.genomes.vector_space",
    "VecPop": "evorobo.genomes.vector_space",
    "BitsSpace": "evorobo.genomes.bits_space",
    "BitsConfig": "evorobo.genomes.bits_space",
    "BitsPop": "evorobo.genomes.bits_space",
    "MessySpace": "evorobo.genomes.messy",
    "GenomeSpace": "evorobo.genomes.space",
    "SpaceBase": "evorobo.genomes.space",
    "draw_ops": "evorobo.genomes.space",
    "GENOME_KINDS": "evorobo.genomes.configs",
}
__all__ = ["Primitive", "PrimitiveSet", "FunctionSet", "Program", "function_set", "GPSpace",
           "GPConfig", "GPPop", "FSMSpace", "FSMConfig", "FSMPop", "VectorSpace", "VectorConfig",
           "VecPop", "BitsSpace", "BitsConfig", "BitsPop", "MessySpace", "GenomeSpace",
           "SpaceBase", "draw_ops", "GENOME_KINDS"]

# Static tools (mypy, pyright, editors) read TYPE_CHECKING as true and see the names
# imported; at run time each is imported on first use (`evorobo._lazy`), so importing
# the package stays light. (A constant, so that the package does not import typing.)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from evorobo.genomes.bits_space import BitsConfig, BitsPop, BitsSpace
    from evorobo.genomes.configs import GENOME_KINDS
    from evorobo.genomes.fsm_space import FSMConfig, FSMPop, FSMSpace
    from evorobo.genomes.gp import Primitive, PrimitiveSet
    from evorobo.genomes.gp_functions import FunctionSet, Program, function_set
    from evorobo.genomes.gp_space import GPConfig, GPPop, GPSpace
    from evorobo.genomes.messy import MessySpace
    from evorobo.genomes.space import GenomeSpace, SpaceBase, draw_ops
    from evorobo.genomes.vector_space import VecPop, VectorConfig, VectorSpace
else:
    __getattr__, __dir__ = lazy(__name__, _NAMES)
