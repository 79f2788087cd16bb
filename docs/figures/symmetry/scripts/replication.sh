#!/bin/sh
# The symmetry study's full replication and sensitivity study. Run once, step by
# step, on 2026-12-15: 500 runs in about 76 min of wall time on the 2-core machine (the times
# of each step are in docs/symmetry-study.md, "The sensitivity study at the chapter's full
# size"). Every command resumes: runs already stored in the database are not run again, so the
# script can be stopped and restarted. Expected times are from the measured exact-kernel speed
# (docs/pursuit-model.md: population 300, 20 generations, N = 5 took 2.91 s in Case A and
# 3.20 s in Case B at load average 12 on the 2-core machine, i.e. about 0.029 s (A) and
# 0.032 s (B) per run x generation x trial); on an idle machine expect roughly half.
set -e
DB=${DB:-results/symmetry-replication.db}
OUT=${OUT:-results/symmetry-replication}
E="nice -n 10 .venv/bin/evorobo study symmetry --db $DB --quiet"

# 1. Baseline at the chapter's full size: A and B, 20 runs, population 300, 300 generations,
#    N = 2, noise 0 % (about 12 min), then the noise sweep 25..100 % at the same size
#    ("identical to Simulation I"; about 49 min).
$E --variant baseline --noise 0 --out "$OUT/baseline-noise0"
$E --variant baseline --out "$OUT/baseline"

# 2. Sensitivity at noise 0, 10 runs per case per variant (runs 0..9; the baseline's 20 runs
#    are analysed beside them). table-class needs no runs (the baseline's, read another way).
$E --variant keep80,heading-axis,walk-target,old-model --runs 10 --noise 0 \
   --out "$OUT/sens-n2"                                  # 4 x about 6 min
$E --variant n5,keep80-n5 --runs 10 --noise 0 --out "$OUT/sens-n5"   # 2 x about 15 min
$E --variant n10 --runs 10 --noise 0 --out "$OUT/sens-n10"           # about 31 min

# 3. The G-P noise readings: the sweep at 25..100 % with 10 runs per case and ratio (noise 0 is
#    the baseline's), about 25 min each.
$E --variant gp-sd1 --runs 20 --noise-runs 10 --out "$OUT/gp-sd1"
$E --variant gp-scale --runs 20 --noise-runs 10 --out "$OUT/gp-scale"

# 4. Every variant in one sensitivity and verdict table (analysis only, under a minute), then
#    the compact summary kept in evorobo (the report and quick runs show it beside theirs).
$E --variant all --analyse-only --out "$OUT/all"
.venv/bin/python -m evorobo_studies.symmetry.analysis.stored "$OUT/all/summary.json" "$DB"
