#!/usr/bin/env python3
"""The one-way rule of DESIGN.md section 2: the product never uses the evaluation.

Product folders: common/, proto_bin/, server/, robot/ (what runs on a robot or the
server). Evaluation folders: tools/ (the synthetic world, benches, experiment, trials)
and tests/ (tests and their support library). Evaluation may use the product; this
fails when the product uses the evaluation, in either of two ways:

  includes  a product source file includes a header by an evaluation path
            (#include "tools/..." or "tests/..."; every header is included by its path
            from the repository root, cmake/FedecHelpers.cmake);
  links     a CMake target defined in a product folder depends on one defined in an
            evaluation folder (read from CMake's own target graph through its file API,
            so links through INTERFACE libraries such as fedec::common count too).

Usage: check_layering.py SOURCE_DIR [--cmake-arg ARG ...]
  Configures SOURCE_DIR into a temporary build folder (nothing is compiled), prints one
  line per violation and exits 1 when there is any, 0 otherwise, 2 when it cannot tell
  (CMake fails to configure).
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

PRODUCT = ("common", "proto_bin", "server", "robot")
EVALUATION = ("tools", "tests")
SOURCE_SUFFIXES = (".h", ".hpp", ".cc", ".cpp", ".c")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]((?:%s)/[^">]+)[">]' % "|".join(EVALUATION))


def wing(folder):
    """'product', 'evaluation' or None for a path relative to the source root."""
    top = folder.replace(os.sep, "/").split("/", 1)[0]
    if top in PRODUCT:
        return "product"
    if top in EVALUATION:
        return "evaluation"
    return None


def include_violations(root):
    found = []
    for top in PRODUCT:
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for name in sorted(files):
                if not name.endswith(SOURCE_SUFFIXES):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root)
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if m:
                            found.append(f"include: {rel}:{number} includes {m.group(1)} "
                                         "(the product never includes the evaluation)")
    return found


def target_graph(root, cmake_args):
    """{name: (source folder, [dependency names])} from CMake's file API."""
    build = tempfile.mkdtemp(prefix="fedec-layering-")
    try:
        query = os.path.join(build, ".cmake", "api", "v1", "query")
        os.makedirs(query)
        open(os.path.join(query, "codemodel-v2"), "w").close()
        run = subprocess.run(["cmake", "-S", root, "-B", build, "-G", "Ninja", *cmake_args],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if run.returncode != 0:
            sys.stderr.write(run.stdout[-4000:])
            raise RuntimeError(f"cmake could not configure {root} (exit {run.returncode})")
        reply = os.path.join(build, ".cmake", "api", "v1", "reply")
        targets = {}
        ids = {}
        for name in os.listdir(reply):
            if name.startswith("target-") and name.endswith(".json"):
                with open(os.path.join(reply, name)) as f:
                    t = json.load(f)
                ids[t["id"]] = t["name"]
                deps = [d["id"] for d in t.get("dependencies", [])]
                targets[t["name"]] = (t["paths"]["source"], deps)
        return {n: (src, sorted(ids.get(d, d) for d in deps)) for n, (src, deps) in targets.items()}
    finally:
        shutil.rmtree(build, ignore_errors=True)


def link_violations(graph):
    found = []
    for name, (folder, deps) in sorted(graph.items()):
        if wing(folder) != "product":
            continue
        for dep in deps:
            dep_folder = graph.get(dep, ("", []))[0]
            if wing(dep_folder) == "evaluation":
                found.append(f"link: {name} ({folder}) depends on {dep} ({dep_folder}) "
                             "(the product never links the evaluation)")
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("source_dir")
    parser.add_argument("--cmake-arg", action="append", default=[],
                        help="one more argument for the configure step (repeatable)")
    parser.add_argument("--print-graph", action="store_true",
                        help="also print every target with its folder and dependencies")
    args = parser.parse_args()
    root = os.path.abspath(args.source_dir)
    try:
        graph = target_graph(root, args.cmake_arg)
    except RuntimeError as e:
        print(f"check_layering: {e}", file=sys.stderr)
        return 2
    if args.print_graph:
        for name, (folder, deps) in sorted(graph.items()):
            print(f"{name} [{folder}] -> {' '.join(deps) or '-'}")
    violations = include_violations(root) + link_violations(graph)
    for v in violations:
        print(v)
    product = sum(1 for folder, _ in graph.values() if wing(folder) == "product")
    print(f"check_layering: {len(violations)} violation(s) in {root} "
          f"({product} product targets of {len(graph)})")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
