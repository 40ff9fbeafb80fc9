"""How much can integrating over time give at most, with per-row posteriors of the MLPs? On the same spliced
test streams: (a) causal with the chunk boundaries known: the decision at a row is the argmax of the mean
log-posterior since its chunk's first row; (b) non-causal: one vote per chunk (mean log-posterior of all of
its rows). Neither is achievable online (the boundaries are unknown); they bound what temporal smoothing of
these per-row posteriors can reach.
usage: python3 bounds.py base|memory SEED..."""
import sys
import numpy as np
from protocol import load, class_block_folds, fold_split, test_streams
from cv import runs_of
from mlp import fit_mlp

inputs = sys.argv[1]
x, y = load()
folds = class_block_folds(y)
for seed in map(int, sys.argv[2:]):
    a = b = n = 0
    for j in range(5):
        tr, te = fold_split(folds, j)
        pr = fit_mlp(x[tr], y[tr], runs_of(tr, y), seed + j, inputs)
        for order, cid in test_streams(y[te], fold=j):
            p = np.log(pr(x[te][order]) + 1e-12); ys = y[te][order]
            for c in np.unique(cid):
                m = cid == c
                cum = np.cumsum(p[m], 0) / np.arange(1, m.sum() + 1)[:, None]
                a += (cum.argmax(1) == ys[m]).sum()
                b += m.sum() * (p[m].mean(0).argmax() == ys[m][0])
                n += m.sum()
    print(f"mlp {inputs} seed {seed}: causal, chunk start known {100 * a / n:.1f} %; whole-chunk vote {100 * b / n:.1f} %")
