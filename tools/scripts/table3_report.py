#!/usr/bin/python3
"""Collects the cells of the paper's Table III (`fedec nav` JSON) into one report.

Input: a directory with one sub-directory per cell, named KIND_WORLD_MODE (see table3.sh),
each holding the r.json that `fedec nav --json` wrote. Output: a markdown report with the
paper's layout (successes per training mode and model, per world, plus the oracles) and a
detail table (collisions, timeouts, the model's error against the oracle, plan times), and
optionally a JSON summary. Standard library only.
"""
import argparse
import json
import os
import sys

WORLDS = ["forest", "parking"]
MODES = [("oracle", "oracle"), ("local", "Local"), ("central", "Central"),
         ("fedavg", "FedAvg"), ("fedec", "Fed-EC")]
KINDS = ["wayfast", "badgr"]
REQUIRED = ["world", "model", "trials", "successes", "collisions", "timeouts"]


def load_cells(cells_dir):
    """Returns {(kind, world, mode): r.json} for every cell directory with an r.json."""
    cells = {}
    for name in sorted(os.listdir(cells_dir)):
        path = os.path.join(cells_dir, name, "r.json")
        parts = name.split("_")
        if len(parts) != 3 or not os.path.isfile(path):
            continue
        with open(path) as f:
            try:
                result = json.load(f)
            except json.JSONDecodeError as e:
                raise SystemExit(f"table3_report: reading {path}: {e}")
        missing = [k for k in REQUIRED if k not in result]
        if missing:
            raise SystemExit(f"table3_report: {path} lacks the fields {missing}")
        cells[tuple(parts)] = result
    return cells


def reached(cell):
    return f"{cell['successes']}/{cell['trials']}" if cell else "-"


def number(value, digits=2):
    """A figure, or "-" where the JSON has none (e.g. a precision with no positive call)."""
    return "-" if value is None else f"{value:.{digits}f}"


def audit_text(cell):
    """The model's error against the oracle on what the trials saw, when the JSON has it."""
    wayfast = cell.get("prediction_vs_oracle")
    if wayfast:
        return (f"ground |err| {wayfast['ground_mean_abs_error']:.3f}, obstacle mu_hat "
                f"{wayfast['obstacle_mean_prediction']:.2f} "
                f"({100 * wayfast['obstacle_share_below_obstacle_mu']:.0f} % < 0.15)")
    badgr = cell.get("collision_prediction_vs_oracle")
    if badgr:
        return (f"in-loop AUC {number(badgr.get('auc'))}, precision "
                f"{number(badgr.get('precision_at_0_5'))}, recall "
                f"{number(badgr.get('recall_at_0_5'))}")
    return "-"


def render(cells):
    lines = ["# Table III: navigation runs (successful runs / trials)", ""]
    any_cell = next(iter(cells.values()), None)
    if any_cell:
        lines += [f"Seed {any_cell.get('seed')}, goals {any_cell.get('goal_distance_m')} m "
                  f"away, a prediction every {any_cell.get('predict_every_steps')} steps of "
                  "0.1 s; the same starts and goals in every cell of a world.", ""]
    lines += ["| world | training mode | WayFAST | BADGR |", "|---|---|---|---|"]
    for world in WORLDS:
        for mode, label in MODES:
            row = [cells.get((kind, world, mode)) for kind in KINDS]
            if any(row):
                lines.append(f"| {world} | {label} | {reached(row[0])} | {reached(row[1])} |")
    lines += ["", "Oracle rows: WayFAST's is the MPC over the world's true traversability, "
              "BADGR's the sampling planner with a perfect collision predictor.", "",
              "| cell | reached | collisions | timeouts | stall recoveries | the model against the "
              "oracle | plan ms median / p95 | cell wall s |", "|---|---|---|---|---|---|---|---|"]
    for (kind, world, mode), cell in sorted(cells.items()):
        lines.append(f"| {kind} {world} {mode} | {reached(cell)} | {cell['collisions']} | "
                     f"{cell['timeouts']} | {cell.get('recoveries', '-')} | {audit_text(cell)} | "
                     f"{number(cell.get('plan_ms_median'), 1)} / "
                     f"{number(cell.get('plan_ms_p95'), 1)} | {number(cell.get('wall_s'), 0)} |")
    return "\n".join(lines) + "\n"


def summary(cells):
    return {"cells": [{"kind": k, "world": w, "mode": m,
                       **{f: c[f] for f in REQUIRED},
                       "wall_s": c.get("wall_s")} for (k, w, m), c in sorted(cells.items())]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", required=True, help="directory of KIND_WORLD_MODE cells")
    parser.add_argument("--out", required=True, help="markdown report to write")
    parser.add_argument("--json", help="JSON summary to write")
    args = parser.parse_args()
    if not os.path.isdir(args.cells):
        sys.exit(f"table3_report: --cells '{args.cells}' is not a directory")
    cells = load_cells(args.cells)
    if not cells:
        sys.exit(f"table3_report: no KIND_WORLD_MODE/r.json cells in '{args.cells}'")
    with open(args.out, "w") as f:
        f.write(render(cells))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(summary(cells), f, indent=1)
    print(f"table3_report: {len(cells)} cells -> {args.out}")


if __name__ == "__main__":
    main()
