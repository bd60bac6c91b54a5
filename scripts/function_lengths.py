#!/usr/bin/env python3
"""The longest functions outside tests, by Universal Ctags' definition ranges.

    scripts/function_lengths.py [--limit N] [--top K] [DIR ...]   (default: src ros)

Prints the K longest function definitions (lines, file:line, name) and exits 1 when any is
longer than --limit (default 120): a function longer than that holds more than one stage or
mode and should be split where it changes what it is doing. Lambdas count toward the function
that holds them. Needs `ctags` (Debian's universal-ctags).
"""
import argparse
import shutil
import subprocess
import sys


def definitions(dirs):
    out = subprocess.run(
        ["ctags", "-R", "--languages=C++", "--kinds-C++=f", "--fields=+ne", "--extras=-q",
         "-o", "-", *dirs],
        check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        fields = line.split("\t")
        name, path = fields[0], fields[1]
        if path.endswith("_test.cc") or "/testing/" in path or name.startswith("__anon"):
            continue
        extra = dict(f.split(":", 1) for f in fields[3:] if ":" in f)
        if "line" in extra and "end" in extra:
            start, end = int(extra["line"]), int(extra["end"])
            yield end - start + 1, f"{path}:{start}", name


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=120)
    parser.add_argument("--top", type=int, default=10)
    parser.add_argument("dirs", nargs="*", default=["src", "ros"])
    args = parser.parse_args()
    if shutil.which("ctags") is None:
        print("function_lengths: needs ctags (apt-get install universal-ctags)", file=sys.stderr)
        return 2
    found = sorted(definitions(args.dirs), reverse=True)
    for length, where, name in found[: args.top]:
        print(f"{length:5d}  {where}  {name}")
    over = [f for f in found if f[0] > args.limit]
    print(f"function_lengths: {len(found)} functions, {len(over)} longer than {args.limit} lines")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
