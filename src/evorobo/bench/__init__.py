"""Benchmarks against peers and references: the ant kernel and whole Santa Fe runs against
DEAP (`ant`, `ant_runs`), the pursuit kernels against each other and a NumPy twin (`pursuit`),
modular-robot episodes against a bare MuJoCo loop (`modular`), and each strategy's ask + tell
against its library (`strategies`), and the studies' set-ups timed on 1 and 2 evaluation
workers (`parallel`) and as their work grows (`scaling`; both are handed the set-ups by
whoever registers them: the book's `bench_parallel`, `evorobo.studies.cli`). `evorobo bench
...` runs them (`cli`); the scripts that run them all (`make bench`) are in tools/bench/. A
task's folder holds only its environment; what measures it against someone else's lives here.

The package sits above the tasks, runs and statistics and below the report and the studies: a
study may use a peer (a DEAP twin), no task imports a benchmark.
"""
