#!/bin/sh
# Causes judged against the model: the structure census of both
# cases, the baseline's runs again (their per-generation bests are not stored in the
# repository), the seeded test, and every verdict and cause recomputed into the stored summary.
# Run on the shared 2-core machine under nice with one worker; the wall times, CPU times, loads
# and results are in docs/symmetry-study.md, "Causes judged against the model".
set -e
DB=${DB:-results/h30-baseline.db}
OUT=${OUT:-results/h30}
CENSUS=${CENSUS:-docs/figures/symmetry/census/default}
E="nice -n 15 .venv/bin/evorobo study symmetry --db $DB --quiet --workers 1"

# 0. The census without GP runs (random robots, the landscape's class optima, basin widths):
#    what docs/symmetry-study.md reports as measured, stored beside the default landscape.
nice -n 15 .venv/bin/evorobo pursuit census --case A,B --out "$CENSUS"
.venv/bin/python -m evorobo_studies.symmetry.search.analysis census "$CENSUS" \
    "evorobo pursuit census --case A,B --out $CENSUS"

# 1. The baseline at full size, noise 0 % (40 runs, about 14 CPU-s each): equal to the stored
#    full study's baseline (checked by step 4).
$E --variant baseline --noise 0 --out "$OUT/baseline-noise0"

# 2. The seeded test: 20 runs per case, generation 0 with 10 % of the chapter's robot (Table 4's
#    tree on Type II morphologies in B, Table 3's on forward Type I morphologies in A).
$E --variant seeded-II,seeded-I --noise 0 --out "$OUT/seeded"

# 3. The census again with the runs' per-generation bests from step 1 (the GP source).
nice -n 15 .venv/bin/evorobo pursuit census --case A,B --gp-db "$DB" --out "$CENSUS"
.venv/bin/python -m evorobo_studies.symmetry.search.analysis census "$CENSUS" \
    "evorobo pursuit census --case A,B --gp-db $DB --out $CENSUS"

# 4. The verdicts and causes by the new rules: the baseline's claims from its runs again, the
#    seeded summaries, every stored variant's claims from its stored texts, merged into
#    src/evorobo_studies/symmetry/data/symmetry_full.json.
$E --variant baseline,seeded-II,seeded-I --noise 0 --analyse-only --out "$OUT/all"
.venv/bin/python -m evorobo_studies.symmetry.analysis.stored --merge-causes "$OUT/all/summary.json" "$DB"

# 5. The GP under the readings that reorder B, 20 runs per case each (about 14 CPU-s a run),
#    into the same database; then the verdicts and causes again with them (their claims and
#    sensitivity rows replace the stored 10-run ones) and the test of docs/symmetry-study.md,
#    "The GP under the readings that reorder B". Run on 2026-12-24: pivot, sd3, walk-target
#    (heading-axis and target-drive left for time); their three summaries were taken together
#    instead of the --analyse-only below (the same claims: each variant's from its own runs).
for v in pivot sd3 walk-target heading-axis target-drive; do
    $E --variant $v --runs 20 --out "$OUT/gp-$v"
done
$E --variant baseline,pivot,sd3,walk-target,heading-axis,target-drive --runs 20 --analyse-only \
    --out "$OUT/readings"
.venv/bin/python -m evorobo_studies.symmetry.analysis.stored --merge-causes "$OUT/readings/summary.json" "$DB"

# 6. The census under the readings that reorder B (no stored landscape for sd3, target-drive
#    and the heading walk: random robots only, or pass --landscape a folder of that reading).
for r in "--turn pivot" "--sensor-sd-deg 3" "--target-drive 1" "--target heading-walk"; do
    nice -n 15 .venv/bin/evorobo pursuit census --case A,B $r \
        --out "results/h30/census-$(echo "$r" | tr -d ' -')"
done
