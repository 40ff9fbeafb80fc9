"""Prints the comparison table from results_*.json (and sharc's own cv JSON for the reference rows).
A results_X-rerun.json (the same deterministic run, repeated with the unfiltered report) supplies X's
'no filter' columns."""
import glob
import json
import os

def pct(v):
    return f"{100 * v:.1f}"

MACS = {"mlp3-25-4": 175, "mlp5-25-4-memory": 225}
rows = []
for path in ["sharc_paper_s%d.json", "sharc_memory_s%d.json"]:
    js = [json.load(open(path % s)) for s in (1, 2, 3)]
    rows.append((f"sharc cv --arch {js[0]['arch']} (C++)", " / ".join(pct(j["accuracy"]) for j in js),
                 " / ".join(pct(j["streamed_accuracy"]) for j in js),
                 " / ".join(pct(j["spliced"]["streamed_accuracy"]) for j in js),
                 " / ".join(pct(j["spliced"]["streamed_balanced_accuracy"]) for j in js),
                 " / ".join(f"{j['spliced']['ece']:.3f}" for j in js),
                 " / ".join(f"{j['spliced']['decision_latency_p50']:.2f}" for j in js) + " ; " +
                 " / ".join(f"{j['spliced']['decision_latency_p90']:.2f}" for j in js), "-", "-", "-", "-"))
for f in sorted(glob.glob("results_*.json")):
    if f.endswith("-rerun.json"):
        continue
    rs = json.load(open(f))
    rerun = f.replace(".json", "-rerun.json")
    raw = json.load(open(rerun)) if os.path.exists(rerun) else rs
    g = lambda k, part, src=rs: " / ".join(pct(r[part][k]) for r in src)
    mean = sum(r["spliced"]["streamed"] for r in rs) / len(rs)
    lat = lambda part, src=rs: (" / ".join(f"{r[part]['p50']:.2f}" for r in src) + " ; " +
                                " / ".join(f"{r[part]['p90']:.2f}" for r in src))
    if "spliced_raw" in raw[0] and not rs[0]["model"].startswith("mlp"):
        nofilter = g("streamed", "spliced_raw", raw) + " ; lat " + lat("spliced_raw", raw)
    elif rs[0]["model"].startswith("mlp"):
        nofilter = "= per sample"
    else:
        nofilter = "-"
    rows.append((rs[0]["model"] + " (python)", g("per_sample", "block"), g("streamed", "block"),
                 g("streamed", "spliced") + f" (mean {pct(mean)})", g("streamed_bal", "spliced"),
                 " / ".join(f"{r['spliced']['ece']:.3f}" for r in rs), lat("spliced"),
                 g("acc_before3N", "spliced") + " ; " + g("acc_after3N", "spliced"),
                 g("per_sample", "spliced"), nofilter,
                 str(rs[0].get("macs_per_update", MACS.get(rs[0]["model"], "-")))))
hdr = ("model", "per sample (block order)", "streamed block", "**streamed spliced** (seeds 1/2/3)", "balanced spliced",
       "ECE spliced", "latency p50 ; p90 [s] (spliced)", "spliced rows before ; after 1st >= 3 N push",
       "per sample, spliced order", "spliced, no 0.05 s filter: acc ; p50 ; p90", "MACs/step")
print("| " + " | ".join(hdr) + " |"); print("|" + "---|" * len(hdr))
for r in rows:
    print("| " + " | ".join(r) + " |")
