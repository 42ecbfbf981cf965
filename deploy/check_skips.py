#!/usr/bin/env python3
"""Fails when a test was skipped or did not run, unless tests/allowed_skips.txt allows it.

ctest exits 0 when tests are skipped (GTEST_SKIP) and the reliability suite counts its
own skips in its JSON, so a check that silently stops running on a fresh machine would go
unnoticed. deploy/test.sh runs this after ctest:

  check_skips.py CTEST_LOG ALLOWED_SKIPS [RELIABILITY_JSON]

CTEST_LOG is ctest's output; the section "The following tests did not run:" lists each
test not run with its reason ("Skipped", "Disabled", "Not Run"). Exit status 1 names every
skip that is not allowed, 0 otherwise.
"""
import json
import os
import re
import sys


def read_allowed(path):
    allowed = {"ctest": [], "reliability": []}
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            kind, _, rest = line.partition(" ")
            pattern, bar, reason = rest.partition(" | ")
            if kind not in allowed or not bar or not reason.strip():
                sys.exit(f"{path}:{number}: expected '<ctest|reliability> <regex> | <reason>'")
            allowed[kind].append(re.compile(pattern.strip()))
    return allowed


def ctest_not_run(log_path):
    """The names of the tests ctest lists as not run, with their reasons."""
    names, inside = [], False
    with open(log_path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith("The following tests did not run:"):
                inside = True
                continue
            if inside:
                m = re.match(r"\s+\d+ - (\S+) \((.+)\)\s*$", line)
                if not m:
                    inside = False
                    continue
                names.append((m.group(1), m.group(2)))
    return names


def main(argv):
    if len(argv) not in (3, 4):
        sys.exit(__doc__)
    allowed = read_allowed(argv[2])
    bad = []
    for name, reason in ctest_not_run(argv[1]):
        if not any(p.search(name) for p in allowed["ctest"]):
            bad.append(f"ctest: {name} ({reason})")
    if len(argv) == 4 and os.path.exists(argv[3]):
        with open(argv[3], encoding="utf-8") as f:
            skipped = json.load(f).get("skipped", [])
        for line in skipped:
            if not any(p.search(line) for p in allowed["reliability"]):
                bad.append(f"reliability: {line}")
    for b in bad:
        print(f"check_skips: not allowed to skip: {b}", file=sys.stderr)
    if bad:
        print(f"check_skips: {len(bad)} skipped test(s) not in {argv[2]}", file=sys.stderr)
        return 1
    print("check_skips: no test skipped beyond tests/allowed_skips.txt")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
