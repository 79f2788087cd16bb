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
__all__ = list(_NAMES)
__getattr__, __dir__ = lazy(__name__, _NAMES)
