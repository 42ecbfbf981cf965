#!/usr/bin/env python3
"""List C++ functions longer than a limit (issue 21: functions that read as their steps).

    tools/scripts/long_functions.py [--max-lines 60] [--root DIR] [--allowed FILE] [DIR ...]

Scans the .h/.cc files under the given folders (default: the product and the evaluation,
common proto_bin server robot tools; test files, *_test.cc and tests/, are skipped) and
prints one line per function whose body spans more than --max-lines lines:

    LINES  path:line  name

longest first. The length counts the lines from the one holding the function's name to
the one holding its closing brace. With --allowed FILE (lines "path name", '#' comments)
it exits 1 when a function not listed there is over the limit, naming each, so a ctest can
keep the list from growing; listed functions are printed with "(allowed)". A listed path
may be a file name alone (conv2d.cc), so that an entry survives a move of its folder.

How it finds functions: it strips comments, string and character literals and
preprocessor lines, then follows the braces. A '{' at namespace or class scope whose
header (the text since the last ';', '{' or '}') has a parameter list and no '=' before
it opens a function; braces after a constructor's ':' that follow a member name are
member initialisers. This is a reader's heuristic, not a C++ parser: it does not expand
macros, so a macro that defines a function is not seen.
"""

import argparse
import os
import re
import sys

DEFAULT_DIRS = ["common", "proto_bin", "server", "robot", "tools"]
SOURCE_SUFFIXES = (".h", ".cc", ".hpp", ".cpp")


def strip_code(text):
    """Blanks comments, literals and preprocessor lines, keeping every newline."""
    out = []
    i, n = 0, len(text)
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start and c in " \t":
            out.append(c)
            i += 1
            continue
        if at_line_start and c == "#":
            # A preprocessor line, with its backslash continuations.
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append("\n")
                    i += 2
                    continue
                i += 1
            continue
        at_line_start = False
        if c == "\n":
            out.append(c)
            at_line_start = True
            i += 1
        elif text.startswith("//", i):
            while i < n and text[i] != "\n":
                i += 1
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append("\n" * text.count("\n", i, end))
            i = end
        elif c == "R" and text.startswith('"', i + 1) and not _ident_before(text, i):
            m = re.match(r'R"([^(\s]{0,16})\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            close = ")" + m.group(1) + '"'
            end = text.find(close, i + m.end())
            end = n if end < 0 else end + len(close)
            out.append('""' + "\n" * text.count("\n", i, end))
            i = end
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():
                out.append(" ")  # a digit separator: 1'000'000
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def _ident_before(text, i):
    return i > 0 and (text[i - 1].isalnum() or text[i - 1] == "_")


def drop_template_heads(header):
    """Removes 'template <...>' prefixes, whose '<>' may nest."""
    while True:
        m = re.search(r"\btemplate\s*<", header)
        if not m:
            return header
        depth, j = 1, m.end()
        while j < len(header) and depth:
            depth += {"<": 1, ">": -1}.get(header[j], 0)
            j += 1
        header = header[: m.start()] + " " + header[j:]


def outside_parens(header):
    depth, kept = 0, []
    for c in header:
        if c in "([":
            depth += 1
        elif c in ")]":
            depth -= 1
        elif depth == 0:
            kept.append(c)
    return "".join(kept)


def function_name(header):
    """The qualified name before the header's first top-level '(' (None if there is none)."""
    depth = 0
    for j, c in enumerate(header):
        if c == "(" and depth == 0:
            m = re.search(r"((?:[\w~]+(?:<[^()]*>)?::)*(?:operator\s*[^\w\s(]+|operator\s+\w+|~?\w+))\s*$",
                          header[:j])
            return m.group(1) if m else None
        if c in "<":
            depth += 1
        elif c in ">" and depth:
            depth -= 1
    return None


CONTROL = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignof"}


def classify(header):
    """What a '{' at namespace or class scope opens: namespace, class, function or other."""
    h = drop_template_heads(header)
    flat = outside_parens(h)
    if re.search(r"\b(namespace|extern)\b", flat):
        return "namespace", None
    if re.search(r"\b(class|struct|union|enum)\b", flat) and "=" not in flat:
        return "class", None
    if "(" not in h:
        return "other", None
    name = function_name(h)
    if name is None or name.split("::")[-1] in CONTROL:
        return "other", None
    before_name = h[: h.find("(")]
    if "=" in before_name and "operator" not in before_name:
        return "other", None  # an initialiser: kTable = {...}, lambdas bound to a name
    return "function", name


def in_ctor_initializers(header):
    """True when header ends inside a constructor's member initialiser list."""
    flat = outside_parens(drop_template_heads(header))
    return re.search(r"\)[^:]*(?<!:):(?!:)", flat.replace("()", ")")) is not None or \
        re.search(r"\)\s*(noexcept\s*)?:(?!:)", header) is not None


def functions_in(text):
    """Yields (name, first_line, last_line) of every function defined in the text."""
    code = strip_code(text)
    stack = []  # entries: [kind, name, start_line]
    header_start = 0
    line = 1
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
            continue
        if c not in "{};":
            continue
        scope = stack[-1][0] if stack else "namespace"
        inside_function = any(e[0] == "function" for e in stack)
        if c == ";":
            if not inside_function and scope != "init":
                header_start = i + 1
            continue
        if c == "{":
            if inside_function or scope == "init":
                stack.append(["block", None, line])
                continue
            header = code[header_start:i]
            if scope in ("namespace", "class") and in_ctor_initializers(header) and \
                    re.search(r"[\w>]\s*$", header):
                stack.append(["init", None, line])
                continue
            kind, name = classify(header) if scope in ("namespace", "class") else ("other", None)
            start = line
            if name:
                # the line holding the name: count the newlines between it and the '{'
                pos = header.rfind(name.split("::")[-1] + "(")
                pos = header.rfind(name.split("::")[-1]) if pos < 0 else pos
                start = line - header[pos:].count("\n")
            stack.append([kind, name, start])
            header_start = i + 1
            continue
        # c == "}"
        if not stack:
            header_start = i + 1
            continue
        kind, name, start = stack.pop()
        if kind == "init":
            continue  # the header goes on: more initialisers or the body follow
        if kind == "function":
            yield name, start, line
        if not any(e[0] == "function" for e in stack):
            header_start = i + 1


def source_files(root, dirs):
    for d in dirs:
        for folder, subdirs, files in os.walk(os.path.join(root, d)):
            subdirs[:] = sorted(s for s in subdirs if s not in ("tests", "build"))
            for f in sorted(files):
                if f.endswith(SOURCE_SUFFIXES) and not re.search(r"_test\.(cc|cpp)$", f):
                    yield os.path.relpath(os.path.join(folder, f), root)


def read_allowed(path):
    allowed = set()
    with open(path, encoding="utf-8") as f:
        for raw in f:
            entry = raw.split("#", 1)[0].split()
            if len(entry) >= 2:
                allowed.add((entry[0], entry[1]))
    return allowed


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dirs", nargs="*", default=DEFAULT_DIRS, help="folders to scan")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(__file__), "..", ".."),
                    help="the repository (default: this script's)")
    ap.add_argument("--max-lines", type=int, default=60, help="longest allowed function")
    ap.add_argument("--allowed", help="file of 'path name' lines that may stay longer")
    args = ap.parse_args()
    if args.max_lines < 1:
        ap.error(f"--max-lines {args.max_lines} must be at least 1")
    root = os.path.normpath(args.root)
    allowed = read_allowed(args.allowed) if args.allowed else set()
    long_ones = []
    for path in source_files(root, args.dirs):
        with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
            text = f.read()
        for name, first, last in functions_in(text):
            if last - first + 1 > args.max_lines:
                long_ones.append((last - first + 1, path, first, name))
    long_ones.sort(key=lambda t: (-t[0], t[1], t[2]))
    new = []
    for lines, path, first, name in long_ones:
        ok = (path, name) in allowed or (os.path.basename(path), name) in allowed
        print(f"{lines:5d}  {path}:{first}  {name}{'  (allowed)' if ok else ''}")
        if not ok:
            new.append(f"{path} {name}")
    print(f"{len(long_ones)} functions over {args.max_lines} lines", file=sys.stderr)
    if args.allowed and new:
        print(f"{len(new)} not in {args.allowed}: split them into their steps "
              "(or, for code another owner is rewriting, list them there with a reason):",
              file=sys.stderr)
        for entry in new:
            print(f"  {entry}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
