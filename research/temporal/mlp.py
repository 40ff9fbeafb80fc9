"""Sanity check: sharc's paper network 3-25-4 (tanh, softmax CE, Adam lr 0.003, batch 64, L2 1e-5 on weights,
Glorot-uniform, <= 200 epochs, early stopping patience 20 on the last 15 % of each class's training rows,
inputs standardised on the training rows), per src/learn/trainer.* and docs/LEARNING.md section 1 (the trainer).
usage: python3 mlp.py base|memory SEED [SEED...]"""
import sys
import numpy as np
from protocol import tail_split
from cv import run_cv, save
from gru import causal_features


def softmax(z):
    z = z - z.max(1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(1, keepdims=True)


def fit_mlp(x, y, runs, seed, inputs='base', hidden=25, lr=3e-3, batch=64, l2=1e-5, epochs=200, patience=20):
    rng = np.random.default_rng(seed)
    # sharc (model_inputs): the memory streams through the training rows in file order, no restart
    feats = lambda q: causal_features(q[:, None, :], inputs)[0][:, 0]
    f = feats(x)
    mu, sd = f.mean(0), f.std(0)
    xs = (f - mu) / sd
    n_in = xs.shape[1]
    tr, va = tail_split(y)
    a1 = np.sqrt(6 / (n_in + hidden)); a2 = np.sqrt(6 / (hidden + 4))
    P = [rng.uniform(-a1, a1, (n_in, hidden)), np.zeros(hidden), rng.uniform(-a2, a2, (hidden, 4)), np.zeros(4)]
    m = [np.zeros_like(p) for p in P]; v = [np.zeros_like(p) for p in P]
    step = 0
    Y = np.eye(4)[y]

    def loss(idx):
        h = np.tanh(xs[idx] @ P[0] + P[1]); p = softmax(h @ P[2] + P[3])
        return -np.mean(np.log(p[np.arange(len(idx)), y[idx]] + 1e-300))
    best, best_P, since = np.inf, None, 0
    for ep in range(epochs):
        perm = rng.permutation(tr)
        for b in range(0, len(perm), batch):
            idx = perm[b:b + batch]
            h = np.tanh(xs[idx] @ P[0] + P[1]); p = softmax(h @ P[2] + P[3])
            g = (p - Y[idx]) / len(idx)
            gW2 = h.T @ g + l2 * P[2]; gb2 = g.sum(0)
            gh = (g @ P[2].T) * (1 - h * h)
            gW1 = xs[idx].T @ gh + l2 * P[0]; gb1 = gh.sum(0)
            step += 1
            for i, gr in enumerate([gW1, gb1, gW2, gb2]):
                m[i] = 0.9 * m[i] + 0.1 * gr; v[i] = 0.999 * v[i] + 0.001 * gr * gr
                P[i] -= lr * (m[i] / (1 - 0.9 ** step)) / (np.sqrt(v[i] / (1 - 0.999 ** step)) + 1e-8)
        vl = loss(va)
        if vl < best:
            best, best_P, since = vl, [p.copy() for p in P], 0
        else:
            since += 1
            if since >= patience:
                break
    P = best_P

    def predict(xq):
        return softmax(np.tanh(((feats(xq) - mu) / sd) @ P[0] + P[1]) @ P[2] + P[3])
    return predict


if __name__ == "__main__":
    inputs = sys.argv[1]  # base (the paper's 3-25-4) or memory (sharc's 5-25-4 direction-memory recogniser)
    name = "mlp3-25-4" if inputs == "base" else "mlp5-25-4-memory"
    res = [run_cv(lambda x, y, r, s: fit_mlp(x, y, r, s, inputs), int(s), name) for s in sys.argv[2:]]
    save(res, f"results_{name}.json")
