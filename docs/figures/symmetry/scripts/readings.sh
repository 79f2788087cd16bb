#!/bin/sh
# Every reading through the landscape and the census, and the GP under every reading where
# Type II is case B's landscape optimum (docs/symmetry-study.md, "Every reading through the
# landscape and the census" and "The GP under the readings that reorder B"). Run on 2026-12-25
# on the shared 2-core machine at nice 10; wall and CPU times, loads and results are there.
# Resumable: each GP command, run again, continues its stored runs.
set -e
DB=${DB:-results/h30-gp.db}      # the database of causes.sh step 5 (the baseline's runs again)
OUT=${OUT:-results/h30}
L=docs/figures/symmetry/landscape
C=docs/figures/symmetry/census
E=".venv/bin/evorobo"
READINGS="pivot-back50 arc50 sd3 sd5 disc range1 target-drive walk-target old-model"
opts() { .venv/bin/python -c "import sys; from evorobo_studies.symmetry.variants.analysis import landscape_options; print(' '.join(landscape_options(sys.argv[1])))" "$1"; }

# 1. Each reading's landscape, both cases into its folder (each case's searches are seeded by
#    the seed alone, so this gives what the session's one-case-a-command runs, joined into one
#    folder, gave).
for r in $READINGS; do
    nice -n 10 $E pursuit landscape --case A,B $(opts $r) --out "$L/$r"
done

# 2. The census of each reading with its landscape's class optima (back50 and brake had theirs).
for r in $READINGS back50 brake; do
    d=$r; [ "$r" = walk-target ] && d=heading-walk
    nice -n 10 $E pursuit census --case A,B $(opts $r) --out "$C/$d"
done

# 3. The stored landscape summary, with every census added to it.
.venv/bin/python -m evorobo_studies.symmetry.search.analysis store $L/default $L/pivot $L/back50 $L/brake \
    $(for r in $READINGS; do printf '%s ' "$L/$r"; done)
for d in default pivot sd3 target-drive heading-walk sd5 disc range1 arc50 pivot-back50 old-model back50 brake; do
    .venv/bin/python -m evorobo_studies.symmetry.search.analysis census "$C/$d" "evorobo pursuit census ... --out $C/$d"
done

# 4. The GP, 20 runs a case, under every reading where Type II is B's landscape optimum that had
#    not yet run (pivot and walk-target ran in causes.sh step 5), the heading axis (named by the
#    issue) and arc turns (under which A's census band is half forward Type I); then the seeded
#    test under the heading-walk target, where Type II is B's optimum at about Table 2's fitness.
for v in back50 brake arc50 pivot-back50 heading-axis old-model range1 seeded-II-walk; do
    nice -n 10 $E study symmetry --variant $v --runs 20 --noise 0 --workers 2 --db "$DB" --quiet \
        --out "$OUT/gp-$v"
done
$E study symmetry --variant baseline,pivot,sd3,walk-target,back50,brake,arc50,pivot-back50,heading-axis,old-model,range1,seeded-II-walk \
    --runs 20 --noise 0 --analyse-only --db "$DB" --out "$OUT/readings"
.venv/bin/python -m evorobo_studies.symmetry.analysis.stored --merge-causes "$OUT/readings/summary.json" "$DB"
