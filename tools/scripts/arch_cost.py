#!/usr/bin/env python3
"""What an instruction-set build costs: `fedec bench train` and `fedec bench dbscan` run
by several `fedec` binaries (e.g. built with -march=native, x86-64-v3 and x86-64), in
alternation so that every build sees the same machine load, printing one JSON object.

  arch_cost.py --fedec native=/path/a --fedec x86-64-v3=/path/b [--repeats 5]

Each run is timed twice: the bench's own median step (wall clock), and the process's CPU
seconds (user + sys, from wait4), which a busy shared machine inflates far less than the
wall clock. Ratios are against the first binary named. Threads are 1, so that one core's
code quality is measured, not the scheduler.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

BENCHES = {
    "train_badgr_lite": ["bench", "train", "--model", "badgr-lite", "--batch", "16",
                         "--iters", "20", "--warmup", "3", "--threads", "1"],
    "train_wayfast_lite": ["bench", "train", "--model", "wayfast-lite", "--batch", "16",
                           "--iters", "6", "--warmup", "2", "--threads", "1"],
    "dbscan_10000x512": ["bench", "dbscan", "--n", "10000", "--dim", "512", "--threads", "1",
                         "--repeats", "3"],
}
FIGURE = {"train_badgr_lite": "step_ms_median", "train_wayfast_lite": "step_ms_median",
          "dbscan_10000x512": "seconds_median"}


def run_once(binary, args):
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
        path = f.name
    try:
        proc = subprocess.Popen([binary] + args + ["--json", path],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        _, status, usage = os.wait4(proc.pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit(f"arch_cost: {binary} {' '.join(args)} failed: "
                     f"{proc.stderr.read().decode(errors='replace')[-400:]}")
        with open(path, encoding="utf-8") as f:
            result = json.load(f)
        return result, usage.ru_utime + usage.ru_stime
    finally:
        os.unlink(path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fedec", action="append", required=True, metavar="NAME=PATH")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--only", default="", help="comma-separated bench names")
    opts = parser.parse_args()
    builds = [tuple(s.split("=", 1)) for s in opts.fedec]
    benches = [b for b in BENCHES if not opts.only or b in opts.only.split(",")]
    samples = {b: {name: {"figure": [], "cpu_s": []} for name, _ in builds} for b in benches}
    for r in range(opts.repeats):
        for bench in benches:
            for name, path in builds:
                result, cpu_s = run_once(path, BENCHES[bench])
                samples[bench][name]["figure"].append(result[FIGURE[bench]])
                samples[bench][name]["cpu_s"].append(cpu_s)
                print(f"arch_cost: repeat {r + 1}/{opts.repeats} {bench} {name}: "
                      f"{FIGURE[bench]} {result[FIGURE[bench]]:.4g}, cpu {cpu_s:.2f} s",
                      file=sys.stderr)
    out = {"repeats": opts.repeats, "load_average": os.getloadavg(), "benches": {}}
    base = builds[0][0]
    for bench in benches:
        entry = {}
        for name, _ in builds:
            s = samples[bench][name]
            entry[name] = {FIGURE[bench]: statistics.median(s["figure"]),
                           "cpu_s_median": statistics.median(s["cpu_s"])}
        for name, _ in builds:
            entry[name]["cpu_ratio_over_" + base] = (
                entry[name]["cpu_s_median"] / entry[base]["cpu_s_median"])
            entry[name]["figure_ratio_over_" + base] = (
                entry[name][FIGURE[bench]] / entry[base][FIGURE[bench]])
        out["benches"][bench] = entry
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
