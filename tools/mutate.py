"""Mutation testing of one package's physics or numerics with the tests that cover it.

    python tools/mutate.py airframe            # or common, master, any table of mutation.toml
    python tools/mutate.py airframe --keep     # keep the copy to inspect survivors
    python tools/mutate.py --list

The repository (without .git, .venv and results) is copied to a fresh temporary folder,
mutmut 3.x is configured there from ``tools/mutation.toml`` (files to mutate, pytest
arguments selecting the tests) and run with ``--max-children`` workers (1 by default:
the machine is shared). The copy isolates concurrent runs from each other and from the
working tree. Prints killed/total per file and the surviving mutants. See
``docs/mutation-testing.md``.
"""

from __future__ import annotations

import argparse
import glob
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
TARGETS = Path(__file__).resolve().parent / "mutation.toml"
IGNORED = (".git", ".venv", "venv", "mutants", "results", "__pycache__", ".pytest_cache",
           ".hypothesis", "*.egg-info", "*.fmu")
#: mutation types left out unless a target sets ``disable``: changed error-message texts
#: (the tests match the messages' key words, not every letter) are noise, not physics
DISABLED = ("string",)
DETECTED = {"killed", "timeout", "segfault", "caught by type check"}


def load_targets(path: Path = TARGETS) -> dict[str, dict]:
    with open(path, "rb") as file:
        targets = tomllib.load(file)
    for name, target in targets.items():
        missing = {"mutate", "tests"} - set(target)
        if missing:
            raise SystemExit(f"{path.name}: [{name}] lacks {', '.join(sorted(missing))}")
    return targets


def files_to_mutate(target: dict, root: Path = REPO) -> list[str]:
    """The repository-relative files a target's ``mutate`` patterns name (sorted)."""
    found = set()
    for pattern in target["mutate"]:
        matches = [Path(p).relative_to(root).as_posix()
                   for p in glob.glob(str(root / pattern), recursive=True)]
        if not matches:
            raise SystemExit(f"mutation target pattern {pattern!r} matches no file")
        found.update(m for m in matches if m.endswith(".py"))
    return sorted(found)


def mutmut_section(files: list[str], tests: list[str], disable=DISABLED) -> str:
    """The ``[tool.mutmut]`` table: top-level packages copied, the given files mutated."""
    packages = sorted({f.split("/")[0] for f in files})
    return "\n".join([
        "[tool.mutmut]",
        f"source_paths = {json.dumps(packages)}",
        f"only_mutate = {json.dumps(files)}",
        f"pytest_add_cli_args_test_selection = {json.dumps(tests)}",
        f"disable_mutation_types = {json.dumps(list(disable))}",
        'pytest_add_cli_args = ["-p", "no:cacheprovider", "-q"]',
        "",
    ])


def prepare_copy(name: str, target: dict, keep: Path | None) -> Path:
    """A private copy of the repository, configured for this target."""
    folder = keep or Path(tempfile.mkdtemp(prefix=f"aerofmu-mutate-{name}-"))
    copy = folder / "repo"
    if copy.exists():
        shutil.rmtree(copy)
    shutil.copytree(REPO, copy, ignore=shutil.ignore_patterns(*IGNORED), symlinks=True)
    pyproject = copy / "pyproject.toml"
    text = re.sub(r"(?ms)^\[tool\.mutmut\].*?(?=^\[|\Z)", "", pyproject.read_text())
    pyproject.write_text(text.rstrip() + "\n\n"
                         + mutmut_section(files_to_mutate(target, copy), target["tests"],
                                        target.get("disable", DISABLED)))
    return copy


def mutmut(copy: Path, *arguments: str, capture: bool = False) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "mutmut", *arguments]
    return subprocess.run(command, cwd=copy, text=True, check=False,
                          stdout=subprocess.PIPE if capture else None)


def results(copy: Path) -> dict[str, str]:
    """Mutant name -> status, from ``mutmut results --all true``."""
    listing = mutmut(copy, "results", "--all", "true", capture=True).stdout
    statuses = {}
    for line in listing.splitlines():
        mutant, sep, status = line.strip().rpartition(": ")
        if sep and "__mutmut_" in mutant:
            statuses[mutant] = status
    return statuses


def module_of(mutant: str) -> str:
    """``fmus.common.isa.x_atmosphere__mutmut_3`` -> ``fmus.common.isa``."""
    return mutant.split(".x")[0] if ".x" in mutant else mutant.rpartition(".")[0]


def score_table(statuses: dict[str, str]) -> tuple[list[tuple], int, int]:
    """Rows (module, killed, total, survivors) and the totals."""
    by_module: dict[str, Counter] = {}
    for mutant, status in statuses.items():
        by_module.setdefault(module_of(mutant), Counter())[status] += 1
    rows, killed_all, total_all = [], 0, 0
    for module in sorted(by_module):
        counts = by_module[module]
        killed = sum(n for status, n in counts.items() if status in DETECTED)
        total = sum(counts.values()) - counts["skipped"]
        rows.append((module, killed, total, dict(counts)))
        killed_all, total_all = killed_all + killed, total_all + total
    return rows, killed_all, total_all


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("target", nargs="?", help="a table of tools/mutation.toml")
    parser.add_argument("--list", action="store_true", help="list the targets and exit")
    parser.add_argument("--max-children", type=int, default=1)
    parser.add_argument("--keep", type=Path, default=None,
                        help="folder to copy into and leave behind (default: a temporary one)")
    parser.add_argument("--mutants", nargs="*", default=(),
                        help="only these mutant names or globs (e.g. 'fmus.common.isa.*')")
    args = parser.parse_args(argv)
    targets = load_targets()
    if args.list or not args.target:
        for name, target in targets.items():
            print(f"{name:<12} {' '.join(target['mutate'])}")
        return 0 if args.list else 2
    if args.target not in targets:
        parser.error(f"unknown target {args.target!r}; known: {', '.join(targets)}")
    target = targets[args.target]
    copy = prepare_copy(args.target, target, args.keep)
    print(f"mutating {', '.join(files_to_mutate(target, copy))}\n  in {copy}\n"
          f"  tests: {' '.join(target['tests'])}", flush=True)
    began = time.monotonic()
    mutmut(copy, "run", "--max-children", str(args.max_children), *args.mutants)
    statuses = results(copy)
    rows, killed, total = score_table(statuses)
    print(f"\nmutation score of {args.target} ({time.monotonic() - began:.0f} s):")
    for module, k, n, counts in rows:
        print(f"  {module:<44} {k:>4}/{n:<4} {k / max(n, 1):6.1%}  {counts}")
    print(f"  {'total':<44} {killed:>4}/{total:<4} {killed / max(total, 1):6.1%}")
    survivors = sorted(m for m, s in statuses.items() if s not in DETECTED | {"skipped"})
    if survivors:
        print(f"\n{len(survivors)} not killed (inspect: cd {copy} && "
              f"{sys.executable} -m mutmut show <name>):")
        for mutant in survivors:
            print(f"  {mutant}: {statuses[mutant]}")
    if args.keep is None and not survivors:
        shutil.rmtree(copy.parent, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
