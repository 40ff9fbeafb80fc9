"""A small causal temporal-convolution network (TCN) intention recogniser.

    a_0 = x (standardised inputs);  a_l[t] = relu(sum_k a_{l-1}[t - k d_l] W_l[k] + b_l),  k = 0..K-1
    logits[t] = a_L[t] Wo + x[t] Vo + bo  (softmax)

Causal (zero history before the first row of a stream), dilations 1, 3, 9, 27 with K = 3: receptive field
81 rows = 0.81 s at 100 Hz. Trained on spliced training sequences (random 1-3 s chunks of the training rows,
concatenated, 4 s each), Adam, early stopping on spliced streams of the last 15 % of each class's training rows.
usage: python3 tcn.py --seeds 1 2 3 [--channels 8] [--updates 600] [--out results.json]
       python3 tcn.py --gradcheck
"""
import argparse
import sys
import time
import numpy as np
from protocol import tail_split
from cv import check_gradients, clipped_adam_step, mean_cross_entropy, run_cv, save
from gru import ChunkSampler, softmax


class TCN:
    def __init__(self, n_in, channels, n_out, rng, K=3, dilations=(1, 3, 9, 27)):
        self.K, self.d = K, dilations
        self.P = {}
        c_in = n_in
        for l, _ in enumerate(dilations):
            a = np.sqrt(6 / (K * c_in + channels))
            self.P[f"W{l}"] = rng.uniform(-a, a, (K * c_in, channels))
            self.P[f"b{l}"] = np.full(channels, 0.01)
            c_in = channels
        a = np.sqrt(6 / (channels + n_out))
        self.P["Wo"] = rng.uniform(-a, a, (channels, n_out)); self.P["Vo"] = np.zeros((n_in, n_out))
        self.P["bo"] = np.zeros(n_out)

    def _stack(self, A, d):
        """A (B, T, C) -> (B, T, K C): [A[t], A[t - d], ..., A[t - (K-1) d]], zeros before the start."""
        B, T, C = A.shape
        S = np.zeros((B, T, self.K * C))
        for k in range(self.K):
            s = k * d
            S[:, s:, k * C:(k + 1) * C] = A[:, :T - s] if s < T else 0
        return S

    def _unstack(self, dS, d, C):
        B, T, _ = dS.shape
        dA = np.zeros((B, T, C))
        for k in range(self.K):
            s = k * d
            if s < T:
                dA[:, :T - s] += dS[:, s:, k * C:(k + 1) * C]
        return dA

    def forward(self, X):
        cache = []
        A = X
        for l, d in enumerate(self.d):
            S = self._stack(A, d)
            Z = S @ self.P[f"W{l}"] + self.P[f"b{l}"]
            A = np.maximum(Z, 0)
            cache.append((S, Z))
        logits = A @ self.P["Wo"] + X @ self.P["Vo"] + self.P["bo"]
        return logits, (X, A, cache)

    def backward(self, dlog, c):
        X, A, cache = c
        g = {}
        g["Wo"] = np.einsum("btc,bto->co", A, dlog); g["Vo"] = np.einsum("bti,bto->io", X, dlog)
        g["bo"] = dlog.sum((0, 1))
        dA = dlog @ self.P["Wo"].T
        for l in range(len(self.d) - 1, -1, -1):
            S, Z = cache[l]
            dZ = dA * (Z > 0)
            g[f"W{l}"] = np.einsum("btk,btc->kc", S, dZ); g[f"b{l}"] = dZ.sum((0, 1))
            if l > 0:
                C = self.P[f"W{l}"].shape[0] // self.K
                dA = self._unstack(dZ @ self.P[f"W{l}"].T, self.d[l], C)
        return g

    def macs(self):
        return sum(self.P[f"W{l}"].size for l in range(len(self.d))) + self.P["Wo"].size + self.P["Vo"].size


def fit_tcn(x, y, runs, seed, channels=8, updates=600, B=64, T=400, lr=3e-3, l2=1e-5, eval_every=20,
            log=sys.stderr):
    rng = np.random.default_rng(seed)
    tr, va = tail_split(y)
    trs, vas = set(tr.tolist()), set(va.tolist())
    runs_tr = [r for r in ([p for p in r if p in trs] for r in runs) if r]
    runs_va = [r for r in ([p for p in r if p in vas] for r in runs) if r]
    mu, sd = x[tr].mean(0), x[tr].std(0)
    F = (x - mu) / sd
    net = TCN(3, channels, 4, rng)
    m = {k: np.zeros_like(v) for k, v in net.P.items()}; v = {k: np.zeros_like(v) for k, v in net.P.items()}
    samp = ChunkSampler(runs_tr, y, rng)
    vs = ChunkSampler(runs_va, y, np.random.default_rng(1000 + seed))
    vpos = [np.concatenate([vs.chunk() for _ in range(12)]) for _ in range(4)]
    vlen = min(len(p) for p in vpos)
    VX = np.stack([F[p[:vlen]] for p in vpos]); VY = np.stack([y[p[:vlen]] for p in vpos])

    def seq():
        p = np.zeros(0, int)
        while len(p) < T:
            p = np.concatenate([p, samp.chunk()])
        return p[:T]
    best, bestP = np.inf, None
    t0 = time.time()
    for it in range(updates):
        pos = np.stack([seq() for _ in range(B)])
        X, Y = F[pos], y[pos]
        logits, c = net.forward(X)
        p = softmax(logits)
        d = p.copy()
        d[np.arange(B)[:, None], np.arange(T)[None, :], Y] -= 1
        d /= B * T
        g = net.backward(d, c)
        for k in g:
            if k.startswith("W") or k == "Vo":
                g[k] += l2 * net.P[k]
        clipped_adam_step(net.P, g, m, v, it, lr, updates)
        if (it + 1) % eval_every == 0 or it + 1 == updates:
            vp = softmax(net.forward(VX)[0])
            vloss = mean_cross_entropy(vp, VY)
            if vloss < best:
                best, bestP = vloss, {k: q.copy() for k, q in net.P.items()}
            print(f"    it {it + 1} train CE {mean_cross_entropy(p, Y):.3f} "
                  f"val CE {vloss:.3f} val acc {(vp.argmax(-1) == VY).mean():.3f} ({time.time() - t0:.0f} s)",
                  file=log, flush=True)
    net.P = bestP

    def predict(xq):
        return softmax(net.forward(((xq - mu) / sd)[None])[0][0])
    return predict


def gradcheck():
    rng = np.random.default_rng(0)
    net = TCN(3, 4, 4, rng, dilations=(1, 2, 3))
    for k in net.P:
        net.P[k] = net.P[k] + 0.3 * rng.standard_normal(net.P[k].shape)
    X = rng.standard_normal((2, 9, 3)); Y = rng.integers(0, 4, (2, 9))

    def loss():
        return -np.log(np.take_along_axis(softmax(net.forward(X)[0]), Y[..., None], -1)).sum()
    lg, c = net.forward(X)
    d = softmax(lg); d[np.arange(2)[:, None], np.arange(9)[None, :], Y] -= 1
    g = net.backward(d, c)
    worst = check_gradients(net.P, loss, g)
    print("gradcheck", "OK" if worst < 1e-6 else "FAILED", f"(worst {worst:.2e}; ReLU kinks can cost ~1e-7)")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--gradcheck", action="store_true")
    ap.add_argument("--seeds", type=int, nargs="*", default=[1])
    ap.add_argument("--channels", type=int, default=8)
    ap.add_argument("--updates", type=int, default=600)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    if a.gradcheck:
        gradcheck(); sys.exit()
    name = f"tcn{a.channels}"

    def fit(x, y, runs, seed):
        return fit_tcn(x, y, runs, seed, channels=a.channels, updates=a.updates)
    res = [run_cv(fit, s, name) for s in a.seeds]
    net = TCN(3, a.channels, 4, np.random.default_rng(0))
    for r in res:
        r["macs_per_update"] = net.macs()
    save(res, a.out or f"results_{name}.json")
