"""sharc's class-block CV protocol, re-implemented (src/learn/folds.cpp, src/learn/stream.cpp, apps/cmd_cv.cpp,
src/core/intention.cpp update_state, include/sharc/random.hpp).

- folds: each class's rows (file order) cut into K contiguous chunks, fold j = chunk j of every class.
- fold j trains with seed S + j.
- spliced stream: sharc's splice() with its own xoshiro256** RNG, bit-exact: the same chunks and orders as
  `sharc cv` (splice seed 1, orders derive_seed(1, j*1000 + r), r = 0..2).
- streamed: first-order filter p += dt/(tau+dt) (raw - p), first row p = raw, tau = 0.05 s, argmax.
- latency: sharc's StreamReport (time from the first row of a new class to the first row whose streamed
  decision is that class; an unrecognised change counts with the time to the next change).
"""
import csv
import os
import numpy as np

# The lab recording (development only, never shipped): $SHARC_RECORDING, or ../shared beside the checkout.
DATA = os.environ.get("SHARC_RECORDING", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..",
                                                      "shared", "data", "prisma-iiwa", "intention_train.csv"))
CLASSES = ["opposite", "coinciding", "coinciding_deviation", "opposite_deviation"]  # sharc's canonical order
DT = 0.01
TAU = 0.05
M64 = (1 << 64) - 1


def load():
    if not os.path.exists(DATA):
        raise SystemExit(f"protocol.py: error: the recording {DATA} does not exist (set SHARC_RECORDING)")
    with open(DATA) as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["force_norm", "angle", "distance", "label"]
    x = np.array([[float(v) for v in r[:3]] for r in rows[1:]])
    y = np.array([CLASSES.index(r[3]) for r in rows[1:]])
    return x, y


# ---- sharc/random.hpp --------------------------------------------------------------------------------
def _splitmix(state):
    state = (state + 0x9E3779B97F4A7C15) & M64
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return state, z ^ (z >> 31)


def derive_seed(seed, stream):
    s = seed ^ ((0xD1B54A32D192ED03 * (stream + 1)) & M64)
    s, _ = _splitmix(s)
    s, z = _splitmix(s)
    return z


class Rng:
    def __init__(self, seed=1):
        s = seed
        self.s = []
        for _ in range(4):
            s, z = _splitmix(s)
            self.s.append(z)

    @staticmethod
    def _rotl(x, k):
        return ((x << k) | (x >> (64 - k))) & M64

    def next(self):
        s = self.s
        result = (self._rotl((s[1] * 5) & M64, 7) * 9) & M64
        t = (s[1] << 17) & M64
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = self._rotl(s[3], 45)
        return result

    def uniform(self, lo=0.0, hi=1.0):
        return lo + (hi - lo) * ((self.next() >> 11) * 2.0 ** -53)

    def below(self, n):
        threshold = ((1 << 64) - n) % n
        while True:
            r = self.next()
            if r >= threshold:
                return r % n

    def shuffle(self, a):
        for i in range(len(a), 1, -1):
            j = self.below(i)
            a[i - 1], a[j] = a[j], a[i - 1]


# ---- folds -------------------------------------------------------------------------------------------
def class_block_folds(y, k=5):
    folds = [[] for _ in range(k)]
    for c in range(len(CLASSES)):
        rows = np.flatnonzero(y == c)
        n = len(rows)
        for j in range(k):
            folds[j].extend(rows[j * n // k:(j + 1) * n // k])
    return [np.array(sorted(f)) for f in folds]


def fold_split(folds, j):
    test = folds[j]
    train = np.array(sorted(np.concatenate([folds[m] for m in range(len(folds)) if m != j])))
    return train, test


def tail_split(y_sub, fraction=0.15):
    """sharc's validation split (positions within y_sub): the last `fraction` of each class's rows."""
    tr, va = [], []
    for c in range(len(CLASSES)):
        rows = np.flatnonzero(y_sub == c)
        held = int(np.ceil(fraction * len(rows))) if len(rows) >= 2 else 0
        cut = len(rows) - min(held, len(rows) - 1)
        tr.extend(rows[:cut]); va.extend(rows[cut:])
    return np.array(sorted(tr)), np.array(sorted(va))


# ---- splice (stream.cpp), dt constant 0.01, no t / user column ----------------------------------------
def splice_order(y_sub, seed, min_s=1.0, max_s=3.0, runs=None, rng=None):
    """Positions (into the subset) in spliced order, and the chunk id of every position.
    `runs`: list of position lists; default: consecutive rows of one class (sharc: the subset has no
    restart, so a run is a maximal stretch of one label)."""
    n = len(y_sub)
    if runs is None:
        runs = []
        for i in range(n):
            if i == 0 or y_sub[i] != y_sub[i - 1]:
                runs.append([])
            runs[-1].append(i)
    rng = rng if rng is not None else Rng(seed)
    chunks = []
    for run in runs:
        at = 0
        first_chunk = len(chunks)
        while at < len(run):
            duration = rng.uniform(min_s, max_s)
            elapsed = 0.0
            chunk = [run[at]]; at += 1
            while at < len(run) and elapsed + DT <= duration + 1e-9:
                elapsed += DT
                chunk.append(run[at]); at += 1
            span = elapsed + DT
            if span < min_s - 1e-9 and len(chunks) > first_chunk:
                chunks[-1].extend(chunk)
            else:
                chunks.append(chunk)
    rng.shuffle(chunks)
    order = np.concatenate([np.array(c) for c in chunks])
    chunk_id = np.concatenate([np.full(len(c), k) for k, c in enumerate(chunks)])
    return order, chunk_id


def test_streams(y_test, repeats=3, splice_seed=1, fold=0):
    """The spliced orders sharc cv uses for fold `fold`."""
    return [splice_order(y_test, derive_seed(splice_seed, fold * 1000 + r)) for r in range(repeats)]


# ---- streamed evaluation ------------------------------------------------------------------------------
class Report:
    """Pooled figures like sharc's StreamReport."""

    def __init__(self):
        self.ps = np.zeros((4, 4)); self.st = np.zeros((4, 4))
        self.lat = []; self.missed = 0
        self.bins = np.zeros((3, 15))
        self.mask_rows = {}  # name -> [correct, total] of streamed decisions

    def add_stream(self, raw, y, tau=TAU, groups=None):
        """raw: (n, 4) posteriors of the stream, computed causally in stream order; y: labels."""
        n = len(y)
        k = DT / (tau + DT) if tau > 0 else 1.0
        p = np.empty_like(raw)
        q = raw[0].copy()
        p[0] = q
        for i in range(1, n):
            q = q + k * (raw[i] - q)
            p[i] = q
        sample = raw.argmax(1)
        best = p.argmax(1)
        np.add.at(self.ps, (y, sample), 1)
        np.add.at(self.st, (y, best), 1)
        conf = p[np.arange(n), best]
        b = np.clip((conf * 15).astype(int), 0, 14)
        np.add.at(self.bins[0], b, 1); np.add.at(self.bins[1], b, conf); np.add.at(self.bins[2], b, best == y)
        t = 0.0; change = 0.0; waiting = False
        for i in range(n):
            if i > 0:
                t += DT
            if i > 0 and y[i] != y[i - 1]:
                if waiting:
                    self.lat.append(t - change); self.missed += 1
                change = t; waiting = True
            if waiting and best[i] == y[i]:
                self.lat.append(t - change); waiting = False
        if waiting:
            self.lat.append(t + DT - change); self.missed += 1
        if groups:
            for name, m in groups.items():
                a = self.mask_rows.setdefault(name, [0, 0])
                a[0] += int((best[m] == y[m]).sum()); a[1] += int(m.sum())
        return best

    @staticmethod
    def _acc(c):
        return np.trace(c) / c.sum()

    @staticmethod
    def _bal(c):
        return np.mean(np.diag(c) / c.sum(1))

    def summary(self):
        lat = np.sort(self.lat)

        def qn(qq):  # sharc's latency_quantile (linear interpolation)
            pos = qq * (len(lat) - 1); i = int(pos); f = pos - i
            return lat[i] * (1 - f) + lat[i + 1] * f if i + 1 < len(lat) else lat[i]
        ece = np.abs(self.bins[2] - self.bins[1]).sum() / self.bins[0].sum()
        out = dict(per_sample=self._acc(self.ps), per_sample_bal=self._bal(self.ps), streamed=self._acc(self.st),
                   streamed_bal=self._bal(self.st), ece=ece, p50=qn(0.5), p90=qn(0.9), changes=len(lat),
                   missed=self.missed)
        for name, (c, t) in self.mask_rows.items():
            out["acc_" + name] = c / t
            out["frac_" + name] = t / self.ps.sum()
        return out


def before_first_push(x_stream, chunk_id, threshold=3.0):
    """True for rows before the first row >= threshold N of their chunk."""
    out = np.zeros(len(chunk_id), bool)
    seen = {}
    for i, (f, c) in enumerate(zip(x_stream[:, 0], chunk_id)):
        if not seen.get(c, False):
            if f >= threshold:
                seen[c] = True
            else:
                out[i] = True
    return out


def fmt(d):
    return " ".join(f"{k}={v:.4f}" if isinstance(v, float) else f"{k}={v}" for k, v in d.items())
