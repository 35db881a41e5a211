"""Seeded, sampled mutation testing of the core modules with mutmut 3 (``make mutate``).

mutmut can run a given list of mutant names but cannot sample, and a full run of the
4,000-odd mutants of the core modules takes hours on a shared 2-core machine. This script

1. lists every mutant name of each core module (one or more files, :data:`CORE`) with
   mutmut's own generator (the same
   names ``mutmut run`` gives them: ``sedmag.physics.radio.x_path_loss_db__mutmut_3``),
2. draws a seeded simple random sample of ``--sample`` names per module (bottom-k of
   ``sha256(seed:name)``, so a mutant of a function whose code is the same in two versions
   of the code is drawn in both, unless the other draws push it out),
3. runs ``mutmut run --max-children N <names...>`` once on the whole sample, and
4. reads mutmut's result files (``mutants/**/*.meta``) and prints, per module, killed /
   survived / timeout / no-tests / other, the score (killed + timeout) / sampled with its
   exact (Clopper-Pearson) binomial 95 % interval, and writes everything to ``--json``.

Run it from the project root (mutmut's configuration is ``[tool.mutmut]`` in
pyproject.toml). ``--report-only`` skips step 3 and reports what the result files hold;
mutants that already have a result are not run again unless ``--rerun`` (all) or
``--rerun-survivors`` (those not killed: adding tests cannot revive a killed mutant, the
test run being deterministic) is given.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
from pathlib import Path

#: The core modules, by the name the report gives them, and their source files (since the
#: layout of issue 19 a module of the earlier reports may be several files: the simulator
#: is world/, the visiting orders planning/ordering/, the path-loss law moved to core/).
CORE: dict[str, tuple[str, ...]] = {
    "world": tuple(f"src/sedmag/world/{m}.py" for m in ("truth", "flight", "station", "score",
                                                          "mission")),
    "localization": ("src/sedmag/physics/localization.py",),
    "radio": ("src/sedmag/core/pathloss.py", "src/sedmag/physics/radio.py"),
    "graph": ("src/sedmag/planning/graph.py",),
    "wsa": ("src/sedmag/planners/wsa.py",),
    "visits": ("src/sedmag/planners/visits.py",),
    "ordering": tuple(f"src/sedmag/planning/ordering/{m}.py" for m in (
        "common", "exact", "lkh", "oracle", "scalable", "tour", "visiting")),
    # issue 25: the areas where a reviewer's injected bugs survived, and their neighbours
    "sectors": ("src/sedmag/planners/sectors.py",),
    "balancing": ("src/sedmag/planners/balancing.py",),
    "energy": ("src/sedmag/physics/energy.py",),
    "validation": ("src/sedmag/core/validation.py", "src/sedmag/core/config.py"),
    "faults": ("src/sedmag/world/faults.py",),
    "study-aggregate": ("src/sedmag/study/aggregate.py",),
    "study-claims": ("src/sedmag/study/claims.py",),
    "study-figures": ("src/sedmag/study/figures.py",),
    "io": tuple(f"src/sedmag/io/{m}.py" for m in ("commit", "flight", "geo", "mission_files")),
}

#: Named sets of modules for ``--modules``: the seven of issue 8 and the nine of issue 25.
GROUPS: dict[str, tuple[str, ...]] = {
    "core": ("world", "localization", "radio", "graph", "wsa", "visits", "ordering"),
    "issue25": ("sectors", "balancing", "energy", "validation", "faults", "study-aggregate",
                "study-claims", "study-figures", "io"),
}


KILLED = ("killed", "timeout")


def mutant_names(path: str) -> list[str]:
    """Every mutant name mutmut 3 gives the functions of one source file."""
    from mutmut.mutation.file_mutation import mutate_file_contents
    from mutmut.utils.format_utils import get_mutant_name

    source = Path(path).read_text()
    mutated = mutate_file_contents(path, source)
    return [get_mutant_name(Path(path), name) for name in mutated.mutant_names]


def sample(names: list[str], k: int, seed: int) -> list[str]:
    """Seeded simple random sample of ``k`` names (all of them if ``k`` is 0 or too big)."""
    if k <= 0 or k >= len(names):
        return sorted(names)

    def rank(name: str) -> str:
        return hashlib.sha256(f"{seed}:{name}".encode()).hexdigest()

    return sorted(sorted(names, key=rank)[:k])


def clopper_pearson(k: int, n: int) -> tuple[float, float]:
    """Exact binomial 95 % interval of a proportion ``k / n``."""
    from scipy.stats import binomtest

    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    return (float(ci.low), float(ci.high))


def read_results(paths: tuple[str, ...]) -> dict[str, str]:
    """Status (killed, survived, timeout, no tests, ...) of each mutant of some files."""
    from mutmut.stats import status_by_exit_code

    out: dict[str, str] = {}
    for path in paths:
        meta = Path("mutants") / (path + ".meta")
        if meta.exists():
            exit_codes = json.loads(meta.read_text())["exit_code_by_key"]
            out.update({name: status_by_exit_code[code] for name, code in exit_codes.items()})
    return out


def _files(module: str) -> tuple[str, ...]:
    """The source files of a core module's name, or the file itself."""
    return CORE.get(module, (module,))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=150, help="mutants per module (0: all)")
    parser.add_argument("--seed", type=int, default=8, help="seed of the sample")
    parser.add_argument("--max-children", type=int, default=1, help="mutmut workers")
    parser.add_argument("--modules", nargs="*", default=list(CORE),
                        help="module names (see CORE), group names (see GROUPS: core, "
                             "issue25) or source files")
    parser.add_argument("--json", default="mutants/sample-results.json", help="output")
    parser.add_argument("--report-only", action="store_true", help="do not run mutmut")
    parser.add_argument("--rerun", action="store_true", help="rerun mutants with a result")
    parser.add_argument("--rerun-survivors", action="store_true",
                        help="rerun the mutants not killed yet (after adding tests)")
    args = parser.parse_args(argv)
    args.modules = [m for name in args.modules for m in GROUPS.get(name, (name,))]

    population = {m: [n for f in _files(m) for n in mutant_names(f)] for m in args.modules}
    drawn = {path: sample(names, args.sample, args.seed) for path, names in population.items()}
    names: list[str] = []
    if not args.report_only:
        # mutmut reruns every mutant it is given by name, so give it only the unchecked ones
        # (a larger --sample with the same seed is a superset: its extra draws run alone).
        for path in args.modules:
            status = read_results(_files(path))
            names += [name for name in drawn[path]
                      if args.rerun or status.get(name, "not checked") == "not checked"
                      or (args.rerun_survivors and status.get(name) not in KILLED)]
    if names:
        cmd = [str(Path(sys.executable).with_name("mutmut")), "run",
               "--max-children", str(args.max_children), *names]
        print(f"mutmut run on {len(names)} sampled mutants", flush=True)
        proc = subprocess.run(cmd, check=False)
        if proc.returncode != 0:
            print(f"mutate: error: mutmut exited with {proc.returncode}", file=sys.stderr)
            return proc.returncode

    report: dict[str, object] = {"seed": args.seed, "sample": args.sample, "modules": {}}
    header = (f"{'module':28} {'pop':>5} {'n':>4} {'kill':>5} {'surv':>5} {'tout':>5}"
              f" {'notest':>6} {'other':>5} {'score':>6}  95% CI")
    print(header)
    for path in args.modules:
        status = read_results(_files(path))
        got = {name: status.get(name, "not generated") for name in drawn[path]}
        counts: dict[str, int] = {}
        for s in got.values():
            counts[s] = counts.get(s, 0) + 1
        killed, timeout = counts.get("killed", 0), counts.get("timeout", 0)
        survived, no_tests = counts.get("survived", 0), counts.get("no tests", 0)
        n = len(got)
        other = n - killed - timeout - survived - no_tests
        low, high = clopper_pearson(killed + timeout, n)
        score = (killed + timeout) / n if n else 0.0
        print(f"{path:28} {len(population[path]):5d} {n:4d} {killed:5d} {survived:5d}"
              f" {timeout:5d} {no_tests:6d} {other:5d} {score:6.1%}  [{low:.1%}, {high:.1%}]")
        report["modules"][path] = {  # type: ignore[index]
            "population": len(population[path]), "sampled": n, "counts": counts,
            "score": score, "ci95": [low, high],
            "not_killed": sorted(k for k, s in got.items() if s not in KILLED),
        }
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(report, indent=1) + "\n")
    print(f"results: {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
