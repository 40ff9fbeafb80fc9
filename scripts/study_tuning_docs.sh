#!/usr/bin/env bash
# Regenerates the measured results of docs/TUNING.md (the sensitivity screening and the Pareto front
# with its validation) and copies them into docs/figures and docs/study:
#   scripts/study_tuning_docs.sh [OUT]        (OUT: the runs' directory, default out/study_docs)
# Resumable: run it again after an interruption and only what is missing is computed. On this 2-core
# machine it takes about half an hour under load (about 220 s of CPU); --scheduler tcp://host:8786 in SHARC_STUDY_ARGS
# runs it on a cluster.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/study_docs}
py=(/usr/bin/python3 -m sharc.study)
export PYTHONPATH=${PYTHONPATH:-build/python}
read -r -a extra <<< "${SHARC_STUDY_ARGS:-}"
# One-at-a-time screening: 100 users x 1 trial, the ideal plant (robot = command: a fifth of the MuJoCo
# plant's CPU time per trial), every parameter of SENSITIVITY_SPACE at both ends of its range.
"${py[@]}" sensitivity --users 100 --trials 1 --plant ideal --out "$out/sensitivity" "${extra[@]}"
# Optuna: 40 trials x 60 users x 1 trial on the ideal plant; the chosen configuration and the default
# validated on 60 users the study never saw (100000 on) x seeds 101-103.
"${py[@]}" tune --n-trials 40 --users 60 --trials 1 --plant ideal --storage "sqlite:///$out/tune/tune.db" \
  --validate-users 60 --validate-seeds 101,102,103 --out "$out/tune" "${extra[@]}"
# The same chosen configuration and the default on the MuJoCo plant (30 unseen users x seeds 101-103):
# the study is complete, so this runs no trial, only the validation.
"${py[@]}" tune --n-trials 40 --users 60 --trials 1 --plant ideal --storage "sqlite:///$out/tune/tune.db" \
  --validate-plant mujoco --validate-users 30 --validate-seeds 101,102,103 --out "$out/tune_mujoco" "${extra[@]}"
mkdir -p docs/figures docs/study
cp "$out/sensitivity/sensitivity.png" "$out/tune/pareto.png" docs/figures/
cp "$out/sensitivity/effects.csv" docs/study/sensitivity_effects.csv
cp "$out/tune/pareto.csv" docs/study/pareto.csv
cp "$out/tune/validation.json" docs/study/validation.json
cp "$out/tune_mujoco/validation.json" docs/study/validation_mujoco.json
echo "docs/figures/{sensitivity,pareto}.png and docs/study/ updated from $out"
