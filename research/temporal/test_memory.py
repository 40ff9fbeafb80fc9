"""Checks causal_features('memory') against a scalar transcription of sharc's advance_direction_memory
(src/core/intention.cpp) on the first 2000 rows, and that carrying the state across calls is exact."""
import math
import numpy as np
from protocol import load
from gru import causal_features
x, _ = load(); x = x[:2000]
primed = started = False; mc = ms = 0.0; ref = []
for f, a, d in x:
    c = math.cos(a); s = math.sqrt(max(0.0, 1 - c * c))
    if not primed or not started:
        mc, ms = c, s; started = f > 0
    else:
        k = -math.expm1(-0.01 * (f / 2.0 + (1.0 / 0.2 if f > 0 else 0.0)))
        mc += k * (c - mc); ms += k * (s - ms)
    primed = True
    ref.append((mc, ms))
ref = np.array(ref)
one = causal_features(x[:, None, :], "memory")[0][:, 0, 3:]
a, st = causal_features(x[:700, None, :], "memory"); b, _ = causal_features(x[700:, None, :], "memory", st)
two = np.concatenate([a, b])[:, 0, 3:]
print("max diff one pass", np.abs(one - ref).max(), "split pass", np.abs(two - ref).max())
