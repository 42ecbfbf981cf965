#!/usr/bin/python3
"""Prints the markdown tables of docs/experiment.md from the result files under
docs/experiment/ (written by tools/scripts/experiment_results.sh), so that the page's
figures are regenerated, never typed in:

    python3 tools/scripts/experiment_tables.py [docs/experiment] > tables.md
"""
import glob
import json
import os
import sys


def load(path):
    with open(path) as f:
        return json.load(f)


# The eps rules' fleets: the gap rule was designed on seed 1 and checked on 11-16; the
# silhouette rule was designed on 1 and 11-16 (after they had been looked at) and checked on
# 2-3 (Table I's full fleets) and 21-26, never looked at while designing it
# (tools/scripts/experiment_results.sh).
def role_of(seed):
    if seed == 1:
        return "design (default fleet)"
    if seed < 11:
        return "check (Table I fleet)"
    return "design (small)" if seed < 21 else "check (small)"


def eps_totals(rows, label, keep):
    totals = {}
    for seed, embedder, c in rows:
        if not keep(seed):
            continue
        for rule, e in c.items():
            t = totals.setdefault((embedder, rule), [0, 0, 0.0])
            t[0] += 1
            t[1] += e["noise_robots"]
            t[2] += e["ari"]
    if not totals:
        return ""
    return "Over the %s: " % label + "; ".join(
        "%s %s: %d noise robots in %d fleets, mean ARI %.3f" % (emb, rule, t[1], t[0], t[2] / t[0])
        for (emb, rule), t in sorted(totals.items())) + "."


def eps_table(root):
    rows = []
    for path in sorted(glob.glob(os.path.join(root, "clustering", "seed-*.json")),
                       key=lambda p: (int(os.path.basename(p).split("-")[1]), p)):
        j = load(path)
        name = os.path.basename(path)[:-5].split("-")
        seed, embedder = int(name[1]), "-".join(name[2:])
        cells = {e["rule"]: e for e in j["eps_rules"]}
        rows.append((seed, embedder, cells))
    if not rows:
        return ""
    out = ["| fleet seed | role | embedder | auto: eps / noise / ARI | gap: eps / noise / ARI "
           "| silhouette: eps / noise / ARI | hand 0.2: noise / ARI |",
           "|---|---|---|---|---|---|---|"]
    for seed, embedder, c in rows:
        def cell(rule, with_eps=True):
            e = c.get(rule)
            if e is None:
                return "-"
            head = "%.3f / " % e["eps"] if with_eps else ""
            return "%s%d / %.2f" % (head, e["noise_robots"], e["ari"])
        out.append("| %d | %s | %s | %s | %s | %s | %s |" % (
            seed, role_of(seed), embedder, cell("auto"), cell("gap"), cell("silhouette"),
            cell("hand", False)))
    out.append("")
    out.append(eps_totals(rows, "fleets 11-16", lambda seed: 11 <= seed <= 16))
    out.append("")
    out.append(eps_totals(rows, "check fleets 2-3 and 21-26",
                          lambda seed: seed < 11 and seed != 1 or seed >= 21))
    return "\n".join(out)


def lr_table(root):
    paths = sorted(glob.glob(os.path.join(root, "lr-sweep", "lr-*.json")),
                   key=lambda p: float(os.path.basename(p)[3:-5]))
    if not paths:
        return ""
    out = ["| lr | Local | Central | FedAvg | Fed-EC | mean of the four | untrained |",
           "|---|---|---|---|---|---|---|"]
    best = None
    for p in paths:
        j = load(p)
        lr = j["learning_rate"]
        losses = [j["modes"][m]["avg_val_loss"] for m in ("local", "central", "fedavg", "fedec")]
        mean = sum(losses) / 4
        if best is None or mean < best[1]:
            best = (lr, mean)
        out.append("| %g | %s | %.4f | %.4f |" % (lr, " | ".join("%.4f" % x for x in losses), mean,
                                                  j["untrained_avg_val_loss"]))
    out.append("")
    out.append("Picked: lr %g (the lowest mean)." % best[0])
    return "\n".join(out)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "docs/experiment"
    for title, text in (("eps rules", eps_table(root)), ("learning rate", lr_table(root))):
        if text:
            print("<!-- %s: tools/scripts/experiment_tables.py -->" % title)
            print(text)
            print()
    for summary in sorted(glob.glob(os.path.join(root, "*", "summary", "summary.md"))):
        print("<!-- %s -->" % os.path.relpath(summary, root))
        with open(summary) as f:
            print(f.read().split("\n---\n")[0])


if __name__ == "__main__":
    main()
