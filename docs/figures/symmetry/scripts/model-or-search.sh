#!/bin/sh
# Model or search: the landscape of the pursuit task under each motor reading, the
# search readings at the chapter's full size, and the stored summaries. Run once on 2026-12-17
# on the shared 2-core machine (load average 10-13: several developers at work); the wall
# times, CPU times and results are in docs/symmetry-study.md, "Model or search". Every study
# command resumes what its database holds; a landscape is recomputed (it is deterministic:
# the same options and seed give the same file).
set -e
DB=${DB:-results/i20-search.db}
OUT=${OUT:-results/i20-search}
LS=${LS:-docs/figures/symmetry/landscape}
E=".venv/bin/evorobo study symmetry --db $DB --quiet"
L=".venv/bin/evorobo pursuit landscape --case A,B"

# 1. The landscape of both cases, the default model and each motor reading (about 170 CPU-s
#    each, i.e. under 2 min on an idle 2-core machine; 11-13 min at load average 12).
$L --out "$LS/default"
$L --turn pivot --out "$LS/pivot"
$L --backward-speed 0.5 --out "$LS/back50"
$L --stop brake --out "$LS/brake"
$L --seed 2021 --out "$LS/default-seed2021"    # the search's own spread (not stored)
.venv/bin/python -m evorobo_studies.symmetry.search.analysis store "$LS/default" "$LS/pivot" \
    "$LS/back50" "$LS/brake"

# 2. The search readings at full size: 20 runs per case, population 300, 300 generations,
#    N = 2, noise 0 % (the baseline's runs are the same as the full replication's).
$E --variant baseline --noise 0 --out "$OUT/baseline-noise0"
for v in mut-node mut60 morph-uniform mutdepth1; do
  $E --variant $v --noise 0 --out "$OUT/$v"
done

# 3. Their sensitivity and verdict rows, the find rates and efforts against the stored
#    landscape, merged into the full study's stored summary (with the verdicts' causes).
$E --variant baseline,mut-node,mut60,morph-uniform,mutdepth1 --noise 0 --analyse-only \
   --out "$OUT/all"
.venv/bin/python -m evorobo_studies.symmetry.analysis.stored --merge-search "$OUT/all/summary.json" "$DB"
.venv/bin/python -m evorobo_studies.symmetry.analysis.stored --figures "$LS/default" "$LS/pivot" \
    "$LS/back50" "$LS/brake" "$LS/default-seed2021"
