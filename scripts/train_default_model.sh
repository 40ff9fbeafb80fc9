#!/usr/bin/env bash
# Reproduces models/default.json, the shipped intention classifier, from simulated users only (never
# from the lab recordings), and evaluates it on a disjoint group of simulated users.
#
#   scripts/train_default_model.sh            # builds bin/sharc in build/ if needed; about 3 s on 2 cores
#   SHARC=build-x/bin/sharc SEED=1 scripts/train_default_model.sh
#   ARCH=memory scripts/train_default_model.sh   # the direction-memory recogniser instead (sharc train --arch)
#
# Protocol (paper Sec. 4; docs/LEARNING.md): the robot moves toward random waypoints under the real
# controller while each simulated user acts out every Table 1 class.
#   round 1: users 0-19, the robot always heads for its waypoint (no classifier in the loop)
#   round 2: users 20-39 with the round-1 classifier in the loop, so the data also holds what the
#            controller sees once it reacts to the operator (e.g. Opposite -> passive, the robot yields)
#   train:   the paper's 3-25-4 on both rounds (--arch paper). Not `sharc train`'s default (--arch memory,
#            the best on the lab recordings): trained on these simulated users, the memory recogniser made
#            the case study worse in closed loop (30 of 36 tasks, mean force -35 % instead of -84 %;
#            research/NOTES.md), so the bundled model stays on the paper's network until that is solved.
ARCH="${ARCH:-paper}"
#   DISTANCE=lab: the training rows carry the lab recorder's distance (sharc generate --distance lab,
#            docs/LEARNING.md) instead of the controller's own; the test users keep the controller's, the
#            features the model meets online. The shipped model is trained with DISTANCE=controller.
DISTANCE="${DISTANCE:-controller}"
#   test:    users 1000-1009, once without and once with the final classifier in the loop
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
SEED="${SEED:-1}"
WORK="${WORK:-build/default-model}"
SHARC="${SHARC:-build/bin/sharc}"
USERS="${USERS:-20}"              # simulated users per round
OUT="${OUT:-models/default.json}" # where the model goes (another path for experiments)
SAMPLES=$((USERS * 2000))
if [ ! -x "$SHARC" ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build build -j"$(nproc)" --target sharc
  SHARC=build/bin/sharc
fi
mkdir -p "$WORK"
# The shipped configuration with the 2-wide kernels, which every x86-64 CPU runs the same way: the data
# then do not depend on the machine's vector width (intention.simd_width), and the trainer runs the
# same kernels, so neither does the model.
CONFIG="$WORK/config.yaml"
sed 's/^  simd_width: 0 /  simd_width: 2 /' config/default.yaml > "$CONFIG"
grep -q '^  simd_width: 2 ' "$CONFIG" || { echo "train_default_model.sh: no 'simd_width: 0' line in config/default.yaml" >&2; exit 1; }

"$SHARC" generate --config "$CONFIG" --users "$USERS" --first-user 0 --seed "$SEED" --samples "$SAMPLES" \
  --distance "$DISTANCE" --out "$WORK/train_open.csv"
"$SHARC" train --data "$WORK/train_open.csv" --out "$WORK/round1.json" --seed "$SEED" --arch "$ARCH"
"$SHARC" generate --config "$CONFIG" --users "$USERS" --first-user "$USERS" --seed "$SEED" --samples "$SAMPLES" \
  --model "$WORK/round1.json" --distance "$DISTANCE" --out "$WORK/train_loop.csv"
"$SHARC" train --data "$WORK/train_open.csv" --data "$WORK/train_loop.csv" --out "$OUT" --seed "$SEED" --arch "$ARCH" \
  --note "scripts/train_default_model.sh (SEED=$SEED): simulated users 0-$((2 * USERS - 1)), see docs/LEARNING.md"

"$SHARC" generate --config "$CONFIG" --users 10 --first-user 1000 --seed "$SEED" --samples 10000 --out "$WORK/test_open.csv"
"$SHARC" generate --config "$CONFIG" --users 10 --first-user 1000 --seed "$SEED" --samples 10000 --model "$OUT" \
  --out "$WORK/test_loop.csv"
echo
echo "== held-out users 1000-1009, robot heading for its waypoints (no classifier in the loop)"
"$SHARC" evaluate --model "$OUT" --data "$WORK/test_open.csv" --splice 1-3
echo
echo "== held-out users 1000-1009, $OUT in the loop"
"$SHARC" evaluate --model "$OUT" --data "$WORK/test_loop.csv" --splice 1-3
