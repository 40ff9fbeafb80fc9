"""A small GRU intention recogniser, trained with truncated BPTT on spliced training streams.

    z = sig(x Wz + h Uz + bz),  r = sig(x Wr + h Ur + br),  n = tanh(x Wn + bn + r * (h Un + bun))
    h' = (1 - z) * n + z * h,   logits = h' Wo + x Vo + bo  (softmax)

Training streams: B parallel streams, each an endless concatenation of random chunks (1-3 s, uniform) of the
training rows (a class drawn with its frequency, a random stretch of one of its contiguous runs), so the class
changes every 1-3 s; the hidden state is carried across TBPTT segments and never reset. Model selection on the
last 15 % of each class's training rows (spliced the same way), by the mean cross-entropy.
usage: python3 gru.py --seeds 1 2 3 [--hidden 16] [--inputs base|memory|rate] [--updates 300] [--out results.json]
       python3 gru.py --gradcheck
"""
import argparse
import sys
import time
import numpy as np
from protocol import tail_split, DT
from cv import check_gradients, clipped_adam_step, mean_cross_entropy, run_cv, save, runs_of


def sig(a):
    return 0.5 * (1.0 + np.tanh(0.5 * a))


def softmax(z):
    z = z - z.max(-1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(-1, keepdims=True)


class GRU:
    names = ["W", "U", "b", "bu", "Wo", "Vo", "bo"]

    def __init__(self, n_in, n_hidden, n_out, rng):
        H = n_hidden
        a = np.sqrt(6 / (n_in + H)); u = np.sqrt(1 / H)
        self.P = dict(W=rng.uniform(-a, a, (n_in, 3 * H)), U=rng.uniform(-u, u, (H, 3 * H)), b=np.zeros(3 * H),
                      bu=np.zeros(3 * H), Wo=rng.uniform(-np.sqrt(6 / (H + n_out)), np.sqrt(6 / (H + n_out)), (H, n_out)),
                      Vo=np.zeros((n_in, n_out)), bo=np.zeros(n_out))
        self.H = H

    def forward(self, X, h0, keep=True):
        """X (T, B, I), h0 (B, H) -> logits (T, B, C), hT, cache."""
        P, H = self.P, self.H
        T = X.shape[0]
        GX = X @ P["W"] + P["b"]
        hs = np.empty((T + 1,) + h0.shape); hs[0] = h0
        cache = []
        h = h0
        for t in range(T):
            gh = h @ P["U"] + P["bu"]
            gx = GX[t]
            z = sig(gx[:, :H] + gh[:, :H])
            r = sig(gx[:, H:2 * H] + gh[:, H:2 * H])
            n = np.tanh(gx[:, 2 * H:] + r * gh[:, 2 * H:])
            h = (1 - z) * n + z * h
            hs[t + 1] = h
            if keep:
                cache.append((z, r, n, gh[:, 2 * H:]))
        logits = hs[1:] @ P["Wo"] + X @ P["Vo"] + P["bo"]
        return logits, h, (X, hs, cache)

    def backward(self, dlogits, c):
        """dlogits (T, B, C) -> grads (no gradient into h0: truncated BPTT)."""
        X, hs, cache = c
        P, H = self.P, self.H
        T = X.shape[0]
        g = {k: np.zeros_like(v) for k, v in self.P.items()}
        g["Wo"] = np.einsum("tbh,tbc->hc", hs[1:], dlogits)
        g["Vo"] = np.einsum("tbi,tbc->ic", X, dlogits)
        g["bo"] = dlogits.sum((0, 1))
        DH = dlogits @ P["Wo"].T
        DA = np.empty((T,) + (X.shape[1], 3 * H))
        DG = np.empty_like(DA)
        dh = np.zeros_like(hs[0])
        UT = P["U"].T
        for t in range(T - 1, -1, -1):
            z, r, n, hn = cache[t]
            dh = dh + DH[t]
            hp = hs[t]
            dn = dh * (1 - z)
            dz = dh * (hp - n)
            dan = dn * (1 - n * n)
            daz = dz * z * (1 - z)
            dar = dan * hn * r * (1 - r)
            DA[t, :, :H] = daz; DA[t, :, H:2 * H] = dar; DA[t, :, 2 * H:] = dan
            DG[t, :, :2 * H] = DA[t, :, :2 * H]; DG[t, :, 2 * H:] = dan * r
            dh = dh * z + DG[t] @ UT
        g["W"] = np.einsum("tbi,tbj->ij", X, DA)
        g["b"] = DA.sum((0, 1))
        g["U"] = np.einsum("tbh,tbj->hj", hs[:-1], DG)
        g["bu"] = DG.sum((0, 1))
        return g

    def macs(self, n_in, n_out):
        H = self.H
        return 3 * H * (n_in + H) + H * n_out + n_in * n_out + 3 * H  # + the r*(.) and blend products


IMPULSE, HOLD = 2.0, 0.2  # sharc's DirectionMemoryConfig defaults [N s], [s]


def n_inputs(mode):
    return {"base": 3, "rate": 4, "memory": 5}[mode]


def causal_features(X, mode, state=None):
    """Model inputs from raw rows X (T, B, 3) = (force_norm, angle, distance), in stream order, carrying
    `state` (per stream) across calls: what the controller could compute online.
    base: the three features; rate: + the force rate [N/s], first-order low-pass 0.05 s;
    memory: + sharc's direction memory (cos, sin) (advance_direction_memory, I = 2 N s, T_h = 0.2 s)."""
    if mode == "base":
        return X, None
    T, B, _ = X.shape
    out = np.empty((T, B, n_inputs(mode)))
    out[..., :3] = X
    f = X[..., 0]
    if mode == "rate":
        prev, q = (f[0].copy(), np.zeros(B)) if state is None else state
        k = DT / (0.05 + DT)
        for t in range(T):
            q = q + k * ((f[t] - prev) / DT - q); prev = f[t]
            out[t, :, 3] = q
        return out, (prev, q)
    c = np.cos(X[..., 1]); s = np.sqrt(np.maximum(0.0, 1 - c * c))
    if state is None:  # the first row of a stream sets the memory (the data's force is never exactly 0)
        mc, ms = c[0].copy(), s[0].copy(); out[0, :, 3] = mc; out[0, :, 4] = ms; t0 = 1
    else:
        (mc, ms), t0 = state, 0
    for t in range(t0, T):
        k = -np.expm1(-DT * (f[t] / IMPULSE + (f[t] > 0) / HOLD))
        mc = mc + k * (c[t] - mc); ms = ms + k * (s[t] - ms)
        out[t, :, 3] = mc; out[t, :, 4] = ms
    return out, (mc, ms)


class ChunkSampler:
    """Endless spliced streams over `runs` (lists of row positions, one class each)."""

    def __init__(self, runs, y, rng, min_rows=100, max_rows=300):
        self.runs = [np.array(r) for r in runs]
        self.rng = rng
        self.lo, self.hi = min_rows, max_rows
        cls = np.array([y[r[0]] for r in self.runs])
        lens = np.array([len(r) for r in self.runs], float)
        self.w = lens / lens.sum()  # a run by its length: classes by frequency

    def chunk(self):
        r = self.runs[self.rng.choice(len(self.runs), p=self.w)]
        L = min(len(r), int(self.rng.integers(self.lo, self.hi + 1)))
        s = int(self.rng.integers(0, len(r) - L + 1))
        return r[s:s + L]


def fit_gru(x, y, runs, seed, hidden=16, inputs="base", updates=300, B=128, S=150, lr=3e-3, l2=1e-5,
            eval_every=20, noise=0.0, log=sys.stderr):
    rng = np.random.default_rng(seed)
    tr, va = tail_split(y)
    trs, vas = set(tr.tolist()), set(va.tolist())
    runs_tr = [[p for p in r if p in trs] for r in runs]
    runs_va = [[p for p in r if p in vas] for r in runs]
    runs_tr = [r for r in runs_tr if len(r) > 0]; runs_va = [r for r in runs_va if len(r) > 0]
    # standardisation: the training rows, their history inputs computed along each contiguous run
    fs = np.concatenate([causal_features(x[np.array(r)][:, None, :], inputs)[0][:, 0] for r in runs_tr])
    mu, sd = fs.mean(0), fs.std(0)
    n_in = n_inputs(inputs)
    net = GRU(n_in, hidden, 4, rng)
    m = {k: np.zeros_like(v) for k, v in net.P.items()}; v = {k: np.zeros_like(v) for k, v in net.P.items()}
    samp = ChunkSampler(runs_tr, y, rng)
    # validation: 4 fixed spliced streams of the held-out rows
    vrng = np.random.default_rng(1000 + seed)
    vs = ChunkSampler(runs_va, y, vrng)
    vpos = [np.concatenate([vs.chunk() for _ in range(12)]) for _ in range(4)]
    vlen = min(len(p) for p in vpos)
    VX = (causal_features(np.stack([x[p[:vlen]] for p in vpos], 1), inputs)[0] - mu) / sd; VY = np.stack([y[p[:vlen]] for p in vpos], 1)
    queues = [np.zeros(0, int) for _ in range(B)]
    h = np.zeros((B, hidden))
    fstate = None
    best, bestP = np.inf, None
    t0 = time.time()
    for it in range(updates):
        cols = []
        for b in range(B):
            while len(queues[b]) < S:
                queues[b] = np.concatenate([queues[b], samp.chunk()])
            cols.append(queues[b][:S]); queues[b] = queues[b][S:]
        pos = np.stack(cols, 1)
        Xr, fstate = causal_features(x[pos], inputs, fstate)
        X, Y = (Xr - mu) / sd, y[pos]
        if noise > 0:
            X = X + noise * rng.standard_normal(X.shape)
        logits, h, cache = net.forward(X, h)
        p = softmax(logits)
        d = p.copy()
        d[np.arange(S)[:, None], np.arange(B)[None, :], Y] -= 1
        d /= S * B
        g = net.backward(d, cache)
        for k in ("W", "U", "Wo", "Vo"):
            g[k] += l2 * net.P[k]
        clipped_adam_step(net.P, g, m, v, it, lr, updates)
        if (it + 1) % eval_every == 0 or it + 1 == updates:
            vl, _, _ = net.forward(VX, np.zeros((VX.shape[1], hidden)), keep=False)
            vp = softmax(vl)
            vloss = mean_cross_entropy(vp, VY)
            if vloss < best:
                best, bestP = vloss, {k: q.copy() for k, q in net.P.items()}
            print(f"    it {it + 1} train CE {mean_cross_entropy(p, Y):.3f} "
                  f"val CE {vloss:.3f} val acc {(vp.argmax(-1) == VY).mean():.3f} ({time.time() - t0:.0f} s)",
                  file=log, flush=True)
    net.P = bestP

    def predict(xq):
        fq = (causal_features(xq[:, None, :], inputs)[0] - mu) / sd
        lg, _, _ = net.forward(fq, np.zeros((1, hidden)), keep=False)
        return softmax(lg[:, 0, :])
    predict.net = net
    return predict


def gradcheck():
    rng = np.random.default_rng(0)
    net = GRU(3, 4, 4, rng)
    for k in net.P:  # nonzero biases / skip so every path is exercised
        net.P[k] = net.P[k] + 0.3 * rng.standard_normal(net.P[k].shape)
    X = rng.standard_normal((6, 2, 3)); Y = rng.integers(0, 4, (6, 2)); h0 = 0.5 * rng.standard_normal((2, 4))

    def loss():
        lg, _, _ = net.forward(X, h0)
        p = softmax(lg)
        return -np.log(np.take_along_axis(p, Y[..., None], -1)).sum()
    lg, _, c = net.forward(X, h0)
    d = softmax(lg)
    d[np.arange(6)[:, None], np.arange(2)[None, :], Y] -= 1
    g = net.backward(d, c)
    worst = check_gradients(net.P, loss, g)
    print("gradcheck", "OK" if worst < 1e-6 else "FAILED", f"(worst {worst:.2e})")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--gradcheck", action="store_true")
    ap.add_argument("--seeds", type=int, nargs="*", default=[1])
    ap.add_argument("--hidden", type=int, default=16)
    ap.add_argument("--inputs", default="base")
    ap.add_argument("--updates", type=int, default=300)
    ap.add_argument("--tau", type=float, default=0.05)
    ap.add_argument("--noise", type=float, default=0.0)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    if a.gradcheck:
        gradcheck(); sys.exit()
    name = f"gru{a.hidden}-{a.inputs}" + (f"-noise{a.noise:g}" if a.noise > 0 else "")

    def fit(x, y, runs, seed):
        return fit_gru(x, y, runs, seed, hidden=a.hidden, inputs=a.inputs, updates=a.updates, noise=a.noise)
    res = [run_cv(fit, s, name, tau=a.tau) for s in a.seeds]
    n_in = n_inputs(a.inputs)
    H = a.hidden
    for r in res:
        r["macs_per_update"] = 3 * H * (n_in + H) + 3 * H + H * 4 + n_in * 4
    save(res, a.out or f"results_{name}.json")
