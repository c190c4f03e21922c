# Merges the reference model's summary (study run full-v4, whose Sf variant failed) and the
# Sf variant's (full-v5-sf, the same case with the extended retry ladder) into the study's
# summary.csv/json layout (src/continuum/study.cpp write_summary), ratios Sf/reference.
import json, math, sys
ref = json.load(open("../full-v4/summary.json"))
sf = json.load(open("../full-v5-sf/summary.json"))
out = dict(ref)
r = next(v for v in ref["variants"] if v["name"] == "reference")
s = next(v for v in sf["variants"] if v["name"] == "sf")
out["variants"] = [r, s]
out["ratios"] = {"sf": {}}
# materials: as the study writes it (the first variant's material table)
lines = ["quantity,reference,sf,ratio_sf_to_reference"]
def cell(x):
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.6g}"
for name, a in r["quantities"].items():
    b = s["quantities"].get(name)
    ratio = None if "_at_" in name or not a else b / a
    if ratio is not None and math.isfinite(ratio):
        out["ratios"]["sf"][name] = ratio
    lines.append(f"{name},{cell(a)},{cell(b)},{cell(ratio)}")
open("summary.csv", "w").write("\n".join(lines) + "\n")
json.dump(out, open("summary.json", "w"), indent=2)
