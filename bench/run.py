"""``make bench``: run every bench/bench_*.py and write bench/results.json.

Each module exposes ``benchmarks()``, a list of dicts:

    name      str, unique
    ours      callable (no arguments): this project's way
    baseline  callable or None (no baseline: a goal on ours' time alone)
    repeat    int: best of ``repeat`` timed calls of each side
    note      optional str, or callable -> str evaluated after the timing
    scale     optional float: multiplies the baseline time (a baseline timed
              on a subsample of the work, e.g. fewer calls)
    warmup    optional callable: run and timed first, reported separately as
              warmup_s (numba compilation, cache loading)
    cold      optional bool: no untimed warm-up call (one-shot measurements
              such as a fresh subprocess or a regeneration)
    max_s     optional goal: ours_s <= max_s
    min_ratio optional goal: baseline_s / ours_s >= min_ratio

Unless ``cold``, each side is called once untimed, then the two sides are
timed alternately, ``repeat`` times each, in the same run.  The table goes
to stdout; bench/results.json gets one record per benchmark: name, ours_s,
baseline_s, ratio, note, machine, and warmup_s, goal, met when they apply.
``--only WORD`` runs the benchmarks whose name contains WORD and updates
their records in results.json, keeping the others.
"""
import argparse
import importlib.util
import json
import os
import platform
import sys
import time
import traceback
from pathlib import Path

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
RESULTS = BENCH / "results.json"
KEYS = {"name", "ours", "baseline", "repeat", "note", "scale", "warmup", "cold", "max_s",
        "min_ratio"}


def machine():
    import numba
    import numpy

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"nproc": os.cpu_count(), "cpu": cpu, "python": platform.python_version(),
            "numpy": numpy.__version__, "numba": numba.__version__}


def discover():
    """(module name, benchmarks() or the exception it raised), sorted by file name."""
    sys.path[:0] = [str(ROOT), str(BENCH)]
    for path in sorted(BENCH.glob("bench_*.py")):
        try:
            spec = importlib.util.spec_from_file_location(path.stem, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[path.stem] = module
            spec.loader.exec_module(module)
            yield path.stem, list(module.benchmarks())
        except Exception as err:  # a broken module must not stop the others
            traceback.print_exc()
            yield path.stem, err


def _check(case, module):
    missing = {"name", "ours", "baseline", "repeat"} - set(case)
    unknown = set(case) - KEYS
    if missing or unknown:
        raise ValueError(f"{module}: benchmark {case.get('name')!r}: "
                         f"missing {sorted(missing)}, unknown {sorted(unknown)}")
    if not (isinstance(case["repeat"], int) and case["repeat"] >= 1):
        raise ValueError(f"{module}: {case['name']}: repeat must be an int >= 1")


def _timed(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def run_case(case):
    """Time one benchmark; returns its record (without machine)."""
    record = {"name": case["name"]}
    if case.get("warmup") is not None:
        record["warmup_s"] = _timed(case["warmup"])
    sides = {"ours": case["ours"]}
    if case["baseline"] is not None:
        sides["baseline"] = case["baseline"]
    if not case.get("cold", False):
        for fn in sides.values():
            fn()
    best = {side: float("inf") for side in sides}
    for _ in range(case["repeat"]):
        for side, fn in sides.items():
            best[side] = min(best[side], _timed(fn))
    record["ours_s"] = best["ours"]
    record["baseline_s"] = best["baseline"] * case.get("scale", 1.0) if "baseline" in best else None
    record["ratio"] = record["baseline_s"] / record["ours_s"] if record["baseline_s"] else None
    note = case.get("note", "")
    record["note"] = note() if callable(note) else note
    goals, met = [], []
    if case.get("max_s") is not None:
        goals.append(f"ours <= {case['max_s']:g} s")
        met.append(record["ours_s"] <= case["max_s"])
    if case.get("min_ratio") is not None:
        goals.append(f"ratio >= {case['min_ratio']:g}")
        met.append(record["ratio"] is not None and record["ratio"] >= case["min_ratio"])
    if goals:
        record["goal"] = "; ".join(goals)
        record["met"] = all(met)
    return record


def _fmt(value, digits=4):
    if value is None:
        return "-"
    return f"{value:.{digits}g}"


def table(records):
    rows = [("name", "ours s", "baseline s", "ratio", "goal", "note")]
    for r in records:
        if "error" in r:
            rows.append((r["name"], "-", "-", "-", "", "ERROR: " + r["error"]))
            continue
        goal = "" if "goal" not in r else f"{r['goal']} [{'met' if r['met'] else 'MISSED'}]"
        note = r["note"] + (f" (warm-up {r['warmup_s']:.3g} s)" if "warmup_s" in r else "")
        rows.append((r["name"], _fmt(r["ours_s"]), _fmt(r["baseline_s"]), _fmt(r["ratio"], 3),
                     goal, note))
    widths = [max(len(row[i]) for row in rows) for i in range(5)]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row[:5], widths)) + "  " + row[5]
             for row in rows]
    lines.insert(1, "-" * len(lines[0]))
    return "\n".join(line.rstrip() for line in lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", action="append", default=[], metavar="WORD",
                        help="run only benchmarks whose name contains WORD (repeatable)")
    parser.add_argument("--out", type=Path, default=RESULTS, help="results file (JSON)")
    args = parser.parse_args(argv)

    info = machine()
    records, failed = [], False
    for module, cases in discover():
        if isinstance(cases, Exception):
            failed = True
            records.append({"name": module, "error": f"benchmarks() failed: {cases!r}"})
            continue
        for case in cases:
            if args.only and not any(word in case.get("name", "") for word in args.only):
                continue
            print(f"running {module}: {case.get('name')} ...", file=sys.stderr, flush=True)
            try:
                _check(case, module)
                record = run_case(case)
            except Exception as err:
                traceback.print_exc()
                failed = True
                record = {"name": case.get("name", module), "error": repr(err)}
            record["machine"] = info
            records.append(record)

    print(table(records))
    print(f"machine: {info['nproc']} cpus, {info['cpu']}; python {info['python']}, "
          f"numpy {info['numpy']}, numba {info['numba']}")
    kept = []
    if args.only and args.out.exists():
        names = {r["name"] for r in records}
        kept = [r for r in json.loads(args.out.read_text()) if r["name"] not in names]
    args.out.write_text(json.dumps(kept + records, indent=2) + "\n")
    print(f"wrote {args.out}")
    missed = [r["name"] for r in records if r.get("met") is False]
    if missed:
        print("goals missed: " + ", ".join(missed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
