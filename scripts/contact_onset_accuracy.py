#!/usr/bin/env python3
# Per-sample accuracy of a model on a `sharc generate` dataset, split into the first 0.1 s of each
# contact (10 rows at 100 Hz; a contact is a run of rows of one user and label without a gap in t) and
# the rest. The MLP is evaluated here in plain Python (tanh hidden layers, argmax of the logits).
#   scripts/contact_onset_accuracy.py models/default.json build/default-model/test_open.csv
import json, math, csv, sys
m = json.load(open(sys.argv[1]))
L = m['layers']; mean = m['input_mean']; std = m['input_std']; names = m['class_names']
def predict(x):
    a = [(x[i]-mean[i])/std[i] for i in range(3)]
    for li, l in enumerate(L):
        z = [l['bias'][r] + sum(l['weights'][r][c]*a[c] for c in range(len(a))) for r in range(len(l['bias']))]
        a = [math.tanh(v) for v in z] if li + 1 < len(L) else z
    return max(range(len(a)), key=lambda k: a[k])
rows = list(csv.DictReader(open(sys.argv[2])))
first = [0, 0]; rest = [0, 0]; prev = None; k = 0
for r in rows:
    key = (r['user'], r['label']); t = float(r['t'])
    if prev is None or prev[0] != key or t - prev[1] > 0.015: k = 0
    else: k += 1
    prev = (key, t)
    ok = names[predict([float(r['force_norm']), float(r['angle']), float(r['distance'])])] == r['label']
    b = first if k < 10 else rest
    b[0] += ok; b[1] += 1
print("first 0.1 s: %d rows (%.1f %%), accuracy %.1f %%; after: accuracy %.1f %%" % (first[1], 100*first[1]/len(rows), 100*first[0]/first[1], 100*rest[0]/rest[1]))
