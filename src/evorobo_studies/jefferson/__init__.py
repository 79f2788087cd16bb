"""`evorobo study jefferson`: Jefferson et al. (1991) at their own scale, 65,536 bit-string FSM
ants (32 states, Genesys's 453-bit encoding) on the John Muir trail, fitness the food eaten in
200 time steps.

The study is one experiment of the normal engine: the ant task with `[genome] kind = "bits"`
(`evorobo.tasks.ant.bits`, varied by `evorobo.genomes.bits_space`), run by the batch runner into
the results store (`--db`; a killed command resumes where its last segment ended, and the
results do not depend on `--workers` or `--eval-workers`). Its analysis (`analysis`) reads the
store: the fitness curves, the seconds a generation took, and the first perfect ant, minimised
(unreachable states removed, equivalent states merged) and shrunk on the trail to say how many
states it needs. What of the setup comes from the public record and what is ours:
docs/memory-study.md.

The package, in the book's shape (docs/architecture.md, "The engine and the book"): `study` (the
`Study`: its options and `run`), `presets` (the experiment), `plan` (the options as
overrides), `analysis` (store -> result, tables, figure), `page` (its report page).

This module is only the package's map: the CLI imports the study (`study`) to list it.
"""
