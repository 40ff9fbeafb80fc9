"""Generic CV driver: a model is (fit(x_train, y_train, train_runs, seed) -> predictor), predictor(x_stream) ->
(n, 4) raw posteriors computed causally in stream order (state carried through the whole stream)."""
import json
import sys
import time
import numpy as np
from protocol import (load, class_block_folds, fold_split, test_streams, Report, before_first_push, fmt)


def runs_of(idx, y):
    """Positions (into idx) of maximal stretches of consecutive file rows with one label."""
    runs = []
    for p in range(len(idx)):
        if p == 0 or idx[p] != idx[p - 1] + 1 or y[idx[p]] != y[idx[p - 1]]:
            runs.append([])
        runs[-1].append(p)
    return runs


def run_cv(fit, seed, name, k=5, tau=0.05, log=sys.stdout):
    x, y = load()
    folds = class_block_folds(y, k)
    block, spliced, spliced_raw = Report(), Report(), Report()  # raw: no posterior filter (tau 0)
    t0 = time.time()
    for j in range(k):
        tr, te = fold_split(folds, j)
        predict = fit(x[tr], y[tr], runs_of(tr, y), seed + j)
        xt, yt = x[te], y[te]
        block.add_stream(predict(xt), yt, tau)
        for order, cid in test_streams(yt, fold=j):
            xs, ys = xt[order], yt[order]
            before = before_first_push(xs, cid)
            p = predict(xs)
            spliced.add_stream(p, ys, tau, groups={"before3N": before, "after3N": ~before})
            spliced_raw.add_stream(p, ys, 0.0, groups={"before3N": before, "after3N": ~before})
        print(f"  {name} seed {seed} fold {j} done ({time.time() - t0:.0f} s)", file=log, flush=True)
    res = dict(model=name, seed=seed, block=block.summary(), spliced=spliced.summary(), spliced_raw=spliced_raw.summary())
    print(f"{name} seed {seed}\n  block:   {fmt(res['block'])}\n  spliced: {fmt(res['spliced'])}\n  spliced, no posterior filter: {fmt(res['spliced_raw'])}", file=log, flush=True)
    return res


def save(results, path):
    def conv(o):
        if isinstance(o, (np.floating, np.integer)):
            return o.item()
        raise TypeError
    json.dump(results, open(path, "w"), indent=1, default=conv)


def check_gradients(params, loss, analytic, step=1e-6):
    """Central differences of `loss()` in every entry of `params` (a dict of arrays, perturbed in place)
    against `analytic` (the same keys); prints each key's relative error and returns the worst."""
    worst = 0.0
    for k, P in params.items():
        num = np.zeros_like(P)
        for idx in np.ndindex(P.shape):
            old = P[idx]
            P[idx] = old + step; lp = loss()
            P[idx] = old - step; lm = loss()
            P[idx] = old
            num[idx] = (lp - lm) / (2 * step)
        rel = np.abs(num - analytic[k]).max() / max(1e-12, np.abs(num).max())
        worst = max(worst, rel)
        print(f"  {k}: max |analytic - numeric| / max |numeric| = {rel:.2e}")
    return worst


def clipped_adam_step(params, grads, m, v, it, lr, updates):
    """One Adam step (0.9, 0.999) on `params` in place: the gradient's norm clipped to 1, the learning rate
    on a cosine from lr down to lr / 10 over `updates` steps."""
    gn = np.sqrt(sum((gg * gg).sum() for gg in grads.values()))
    if gn > 1.0:
        for k in grads:
            grads[k] /= gn
    lr_t = lr * (0.1 + 0.9 * 0.5 * (1 + np.cos(np.pi * it / updates)))
    for k in params:
        m[k] = 0.9 * m[k] + 0.1 * grads[k]; v[k] = 0.999 * v[k] + 0.001 * grads[k] ** 2
        params[k] -= lr_t * (m[k] / (1 - 0.9 ** (it + 1))) / (np.sqrt(v[k] / (1 - 0.999 ** (it + 1))) + 1e-8)


def mean_cross_entropy(p, labels):
    """Mean -log p[label] over every position of `p` (..., classes)."""
    return -np.mean(np.log(np.take_along_axis(p, labels[..., None], -1) + 1e-12))
