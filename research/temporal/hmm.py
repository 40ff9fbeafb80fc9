"""Exploratory (not asked for; a grid on the test folds, reported whole): temporal filters on the MLPs'
per-row posteriors, in place of the 0.05 s posterior filter, on the same spliced streams.
  hmm h b : forward filter, class persistence: a' = (1 - h) a + h prior, a <- a' * (p / prior)^b, normalised
  logema T: first-order filter (time constant T) on the log-posteriors, argmax
usage: python3 hmm.py base|memory SEED..."""
import sys
import numpy as np
from protocol import load, class_block_folds, fold_split, test_streams, Report, before_first_push
from cv import runs_of
from mlp import fit_mlp

inputs = sys.argv[1]
x, y = load()
folds = class_block_folds(y)
filters = [("hmm", h, b) for h in (0.005, 0.01, 0.02) for b in (0.1, 0.2, 0.5, 1.0)] + \
          [("logema", T, None) for T in (0.1, 0.2, 0.3, 0.5)]


def apply(p, prior, f):
    kind, a1, a2 = f
    out = np.empty_like(p)
    if kind == "hmm":
        lik = (p / prior) ** a2
        a = prior * lik[0]; a /= a.sum(); out[0] = a
        for i in range(1, len(p)):
            a = ((1 - a1) * a + a1 * prior) * lik[i]; a /= a.sum(); out[i] = a
    else:
        k = 0.01 / (a1 + 0.01); lp = np.log(p + 1e-12); q = lp[0].copy(); out[0] = q
        for i in range(1, len(p)):
            q = q + k * (lp[i] - q); out[i] = q
        out = np.exp(out - out.max(1, keepdims=True)); out /= out.sum(1, keepdims=True)
    return out


for seed in map(int, sys.argv[2:]):
    reps = {f: (Report(), Report()) for f in filters}
    for j in range(5):
        tr, te = fold_split(folds, j)
        pr = fit_mlp(x[tr], y[tr], runs_of(tr, y), seed + j, inputs)
        prior = np.bincount(y[tr], minlength=4) / len(tr)
        streams = [(x[te], y[te], None)] + [(x[te][o], y[te][o], c) for o, c in test_streams(y[te], fold=j)]
        for k, (xs, ys, cid) in enumerate(streams):
            p = pr(xs)
            for f in filters:
                q = apply(p, prior, f)
                if k == 0:
                    reps[f][0].add_stream(q, ys, tau=0)
                else:
                    bf = before_first_push(xs, cid)
                    reps[f][1].add_stream(q, ys, tau=0, groups={"b": bf, "a": ~bf})
    for f in filters:
        bl, sp = reps[f][0].summary(), reps[f][1].summary()
        print(f"mlp-{inputs} seed {seed} {f[0]} {f[1]} {f[2]}: block {100 * bl['streamed']:.1f} spliced "
              f"{100 * sp['streamed']:.1f} bal {100 * sp['streamed_bal']:.1f} p50 {sp['p50']:.2f} p90 {sp['p90']:.2f} "
              f"before3N {100 * sp['acc_b']:.1f} after {100 * sp['acc_a']:.1f}", flush=True)
