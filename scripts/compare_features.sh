#!/usr/bin/env bash
# The paper's features against the rich inputs (docs/LEARNING.md, "Rich inputs"), like for like: per seed
# and training set (simulated users 0-19: the dataset generator's class blocks, or the guided recorder's
# protocol sessions; with the motion columns), three recognisers trained on exactly those rows (the paper's 3-25-C, the memory recogniser on
# the paper's features, the memory recogniser on the rich inputs), evaluated on users 1000-1019 never
# trained on:
#   sessions: the guided recorder's protocol (ros/config/protocol.yaml), streamed as performed, so every
#             change of class is the operator's own (no splice, no join to read);
#   spliced:  the generator's class blocks of users 1000-1009, cut into 1-3 s chunks and shuffled.
# SEEDS (default "1 2 3"), OUT (default build/compare-features), SHARC (default build/bin/sharc).
set -euo pipefail
cd "$(dirname "$0")/.."
SHARC=${SHARC:-build/bin/sharc}
OUT=${OUT:-build/compare-features}
SEEDS=${SEEDS:-1 2 3}
PROTOCOL=${PROTOCOL:-ros/config/protocol.yaml}
mkdir -p "$OUT"
for s in $SEEDS; do
  d="$OUT/seed$s"
  mkdir -p "$d"
  "$SHARC" generate --users 20 --first-user 0 --seed "$s" --samples 40000 --features rich --quiet --out "$d/train_blocks.csv"
  "$SHARC" generate --users 20 --first-user 0 --seed "$s" --protocol "$PROTOCOL" --features rich --quiet \
    --out "$d/train_sessions.csv"
  "$SHARC" generate --users 20 --first-user 1000 --seed "$s" --protocol "$PROTOCOL" --features rich --quiet \
    --out "$d/test_sessions.csv"
  "$SHARC" generate --users 10 --first-user 1000 --seed "$s" --samples 10000 --features rich --quiet \
    --out "$d/test_blocks.csv"
  for t in blocks sessions spliced; do
    # spliced: the sessions cut into 1-3 s chunks and shuffled before training (joins in the training rows)
    data="$d/train_$t.csv" extra=()
    if [ "$t" = spliced ]; then data="$d/train_sessions.csv" extra=(--splice 1-3 --splice-seed "$s"); fi
    "$SHARC" train --data "$data" "${extra[@]}" --arch paper --seed "$s" --quiet --out "$d/$t.paper3.json" > /dev/null
    "$SHARC" train --data "$data" "${extra[@]}" --arch memory --features paper --seed "$s" --quiet \
      --out "$d/$t.memory.json" > /dev/null
    "$SHARC" train --data "$data" "${extra[@]}" --arch memory --features rich --seed "$s" --quiet \
      --out "$d/$t.rich.json" > /dev/null
    for m in paper3 memory rich; do
      "$SHARC" evaluate --model "$d/$t.$m.json" --data "$d/test_sessions.csv" --json > "$d/$t.$m.sessions.json"
      "$SHARC" evaluate --model "$d/$t.$m.json" --data "$d/test_blocks.csv" --splice 1-3 --splice-seed "$s" --json \
        > "$d/$t.$m.blocks.json"
    done
  done
  echo "seed $s done"
done
/usr/bin/python3 scripts/compare_features.py "$OUT" $SEEDS
