#!/usr/bin/env python3
"""Summary of scripts/eval_items.sh: one row per scene (rack, item, class balance, and per model the plain and
balanced prediction error and the expected picks with the classifier and at random), written as
docs/evaluation/items_summary_<count><suffix>.md and .json (suffix "_feasible" for --candidates feasible runs,
whose rows also give the feasible fraction of the draws). Standard library only.

    eval_items_summary.py OUT COUNT [--suffix SUFFIX] SCENE...
"""
import json
import os
import sys


def fmt(stat, scale=1.0, digits=1, unit=""):
    if stat is None or stat.get("mean") is None:
        return "n/a"
    return f"{scale * stat['mean']:.{digits}f}{unit} ± {scale * stat['std']:.{digits}f}"


def main():
    out, count, scenes = sys.argv[1], sys.argv[2], sys.argv[3:]
    suffix = ""
    if scenes[:1] == ["--suffix"]:
        suffix, scenes = scenes[1], scenes[2:]
    rows, md = [], []
    md.append(f"| scene | examples | valid | model | train err | pred. err | pred. bal. err | picks (classifier) "
              f"| picks (random) |")
    md.append("|---|---|---|---|---|---|---|---|---|")
    for s in scenes:
        path = os.path.join(out, f"{s}_{count}{suffix}.json")
        if not os.path.exists(path):
            log = os.path.join(out, f"{s}_{count}{suffix}.log")
            reason = open(log).read().strip().splitlines()[-1] if os.path.exists(log) else "not run"
            rows.append({"scene": s, "count": int(count), "error": reason})
            md.append(f"| {s} | {count} | – | – | – | – | – | – | – ({reason.split(': ', 1)[-1][:90]}) |")
            continue
        v = json.load(open(path))
        b = v["class_balance"]
        entry = {"scene": s, "container": v["container"], "objects": v["objects"], "count": v["count"],
                 "valid": b["valid"], "valid_fraction": b["valid_fraction"], "reasons": b["reasons"], "models": []}
        if "feasible_fraction" in v:
            entry["feasible_fraction"] = v["feasible_fraction"]
        for m in v["models"]:
            entry["models"].append({k: m[k] for k in ("model", "train_error", "prediction_error",
                                                      "prediction_balanced_error", "picks_classifier",
                                                      "picks_random")})
            feasible = f", feasible {100 * v['feasible_fraction']:.0f}%" if "feasible_fraction" in v else ""
            md.append(f"| {s} | {v['count']} | {b['valid']} ({100 * b['valid_fraction']:.1f}%{feasible}) | {m['model']} | "
                      f"{fmt(m['train_error'], 100, 1, '%')} | {fmt(m['prediction_error'], 100, 1, '%')} | "
                      f"{fmt(m['prediction_balanced_error'], 100, 1, '%')} | {fmt(m['picks_classifier'], 1, 2)} | "
                      f"{fmt(m['picks_random'], 1, 2)} |")
        rows.append(entry)
    protocol = ("eval_placer --placing-points upper" + (" --candidates feasible" if suffix == "_feasible" else "") +
                ", 5 stratified 70/30 splits, balanced class weights, grid search on balanced error")
    with open(os.path.join(os.path.dirname(out), f"items_summary_{count}{suffix}.json"), "w") as f:
        json.dump({"count": int(count), "protocol": protocol, "scenes": rows}, f, indent=1)
        f.write("\n")
    with open(os.path.join(os.path.dirname(out), f"items_summary_{count}{suffix}.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
