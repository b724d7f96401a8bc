#!/usr/bin/env python3
"""Checks the allowed include directions between the source folders (docs/architecture.md).

    scripts/check_includes.py [ROOT]                       exit 0 if every include is allowed
    scripts/check_includes.py --expect-violations N ROOT   exit 0 iff exactly N are found

Every "quoted" include of a source file under ROOT must start with one of the prefixes its
folder may include (the longest folder rule that contains the file applies); the library headers
named in LIBRARIES may only be included from the folders listed there. tests/ and fuzz/ may
include everything. A violation prints FILE:LINE: the include and the rule it breaks.
"""
import pathlib
import re
import sys

# folder -> prefixes it may include (its own folder is always allowed)
RULES = {
    "engine/core/": ["engine/core/"],
    "engine/spec/": ["engine/core/"],
    "engine/results/": ["engine/core/", "engine/spec/"],
    "engine/run/": ["engine/core/", "engine/spec/", "engine/results/"],
    "sim/arm/": ["engine/core/", "sim/arm/"],
    "sim/tools/": ["engine/core/", "sim/arm/"],
    "sim/task/": ["engine/core/", "sim/arm/", "sim/tools/"],
    "sim/fixtures/": ["engine/core/", "sim/task/"],
    "algorithms/nn/": ["engine/core/"],
    "algorithms/curriculum/": ["engine/core/"],
    "algorithms/replay/": ["engine/core/", "algorithms/curriculum/"],
    "algorithms/models/": ["engine/core/", "algorithms/nn/"],
    "algorithms/learners/": ["engine/core/", "algorithms/nn/", "algorithms/replay/"],
    "algorithms/agents/": ["engine/core/", "algorithms/"],
    "experiments/bench/": ["engine/", "sim/", "algorithms/"],
    "experiments/cli/": ["engine/", "sim/", "algorithms/", "experiments/bench/"],
    "tests/": [""],
    "fuzz/": [""],
}
# Prefixes nobody outside the named folder may include, whatever RULES say.
PRIVATE = {"sim/arm/internal/": ["sim/arm/", "tests/sim/arm/internal/"]}
# Library headers (by prefix of the <...> name) and the folders that may include them.
LIBRARIES = {
    "toml++/": ["engine/spec/", "experiments/", "tests/", "fuzz/"],
    "Simbody": ["sim/arm/internal/", "tests/"],
    "SimTK": ["sim/arm/", "sim/tools/render.cc", "tests/"],
    "CLI/": ["experiments/cli/", "tests/"],
    "hdf5.h": ["engine/results/", "engine/run/", "engine/core/build_info_runtime.cc",
               "experiments/", "tests/", "fuzz/"],
    "oneapi/": ["algorithms/nn/", "tests/"],
}
SOURCES = ("engine", "sim", "algorithms", "experiments", "tests", "fuzz")
SKIP = ("tests/include_check/",)  # the planted tree of the checker's own test
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def rule_for(path):
    folders = [f for f in RULES if path.startswith(f)]
    return max(folders, key=len) if folders else None


def violations(root):
    found = []
    for top in SOURCES:
        for file in sorted((root / top).rglob("*")):
            if file.suffix not in (".h", ".cc") or not file.is_file():
                continue
            path = file.relative_to(root).as_posix()
            if path.startswith(SKIP):
                continue
            folder = rule_for(path)
            for number, line in enumerate(file.read_text(errors="replace").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                kind, name = m.groups()
                problem = check(path, folder, kind, name)
                if problem:
                    close = ">" if kind == "<" else '"'
                    found.append(f"{path}:{number}: #include {kind}{name}{close}: {problem}")
    return found


def check(path, folder, kind, name):
    if kind == "<" or name.split("/")[0] not in SOURCES:
        for prefix, allowed in LIBRARIES.items():
            if name.startswith(prefix) and not any(path.startswith(a) for a in allowed):
                return f"{prefix}* may only be included from {', '.join(allowed)}"
        return None
    if "/" not in name:
        return None  # a generated or local header
    for prefix, owners in PRIVATE.items():
        if name.startswith(prefix) and not any(path.startswith(o) for o in owners):
            return f"{prefix} is private to {owners[0]}"
    if folder is None:
        return "this folder has no include rule (add one to scripts/check_includes.py)"
    allowed = list(dict.fromkeys([folder] + RULES[folder]))
    if any(name.startswith(a) for a in allowed):
        return None
    return f"{folder} may include only {', '.join(allowed)}"


def main(argv):
    expect = None
    if len(argv) >= 2 and argv[0] == "--expect-violations":
        expect = int(argv[1])
        argv = argv[2:]
    root = pathlib.Path(argv[0] if argv else pathlib.Path(__file__).resolve().parent.parent)
    found = violations(root)
    for v in found:
        print(v)
    if expect is not None:
        print(f"{len(found)} violation(s), expected {expect}")
        return 0 if len(found) == expect else 1
    print(f"include directions: {len(found)} violation(s)")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
