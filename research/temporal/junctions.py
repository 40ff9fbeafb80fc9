"""Protocol caveat: how visible are the splice junctions in the features? |row-to-row change| of each feature
inside chunks vs across junctions (test streams of seed-1 orders, all folds)."""
import numpy as np
from protocol import load, class_block_folds, fold_split, test_streams
x, y = load()
folds = class_block_folds(y)
inside, junction = [], []
for j in range(5):
    tr, te = fold_split(folds, j)
    for o, c in test_streams(y[te], fold=j):
        d = np.abs(np.diff(x[te][o], axis=0)); jn = c[1:] != c[:-1]
        inside.append(d[~jn]); junction.append(d[jn])
inside, junction = np.concatenate(inside), np.concatenate(junction)
for k, name in enumerate(["force_norm [N]", "angle [rad]", "distance [m]"]):
    thr = np.quantile(inside[:, k], 0.999)
    print(f"{name}: inside chunks median {np.median(inside[:, k]):.4g}, 99.9th pct {thr:.4g}; across junctions "
          f"median {np.median(junction[:, k]):.4g}; junctions above the inside 99.9th pct: {100 * (junction[:, k] > thr).mean():.0f} %")
print(f"{len(junction)} junctions, {len(inside)} inside steps")
