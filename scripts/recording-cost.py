#!/usr/bin/env python3
"""Recording cost of several quadest builds, measured side by side on a shared machine.

usage: scripts/recording-cost.py [--rounds N] [--bench] [--scenario FILE] LABEL=BINARY ...   (from the repository root)

For N rounds, for each build in turn (interleaved, so every build sees the same load over the session):
- default: runs `BINARY run FILE --no-record`, then `BINARY run FILE --out TMP.rrd`, and keeps the ratio of the
  pair's wall times and of their CPU times (user + sys of the child); FILE is `quadest bench`'s own scenario
  (`BENCH_SCENARIO` in src/bench.rs: 10 s at 1 kHz, one estimator, recorded at 100 Hz) unless --scenario names one;
- --bench: runs `BINARY bench --rounds 7 --runs 16` and keeps its recording ratio (the median of its 21 pairs).
Prints per build the median ratio and the interquartile range, and (run pairs) the median CPU time of the recorded
runs over the median of every build's unrecorded runs pooled (they run the same code path). The CPU-time ratio is the steadier figure on a
loaded machine: the background encoding of the recording then gets no free core, so its CPU time is wall time.
"""
import argparse
import os
import re
import resource
import statistics
import subprocess
import tempfile
import time


def timed(args):
    """Wall and CPU seconds of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def bench_scenario(directory):
    """`BENCH_SCENARIO` of src/bench.rs, written to a file in `directory` (recorded at the default 100 Hz, as the
    bench records it)."""
    with open(os.path.join(os.path.dirname(__file__), "..", "src", "bench.rs"), encoding="utf-8") as f:
        match = re.search(r'pub const BENCH_SCENARIO: &str = "(.*?)";', f.read(), re.S)
    if not match:
        raise SystemExit("src/bench.rs: no BENCH_SCENARIO")
    path = os.path.join(directory, "bench.yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(match.group(1))
    return path


def bench_ratio(binary):
    out = subprocess.run([binary, "bench", "--rounds", "7", "--runs", "16"], capture_output=True, text=True,
                         check=True).stdout
    match = re.search(r"\(([0-9.]+)× the run without recording", out)
    if not match:
        raise SystemExit(f"{binary}: no recording line in its bench output")
    return float(match.group(1))


def spread(values):
    if len(values) < 2:
        return f"{statistics.median(values):.2f}×"
    q1, _, q3 = statistics.quantiles(values, n=4)
    return f"{statistics.median(values):.2f}× (IQR {q1:.2f}–{q3:.2f})"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=30)
    parser.add_argument("--bench", action="store_true")
    parser.add_argument("--scenario", help="scenario file for the `run` pairs (default: the bench's)")
    parser.add_argument("builds", nargs="+", metavar="LABEL=BINARY")
    args = parser.parse_args()
    builds = [b.split("=", 1) for b in args.builds]
    results = {label: {"wall": [], "cpu": [], "plain_cpu": [], "rec_cpu": []} for label, _ in builds}
    with tempfile.TemporaryDirectory() as tmp:
        scenario = args.scenario or bench_scenario(tmp)
        for _ in range(args.rounds):
            for label, binary in builds:
                r = results[label]
                if args.bench:
                    r["wall"].append(bench_ratio(binary))
                    continue
                w0, c0 = timed([binary, "run", scenario, "--no-record"])
                w1, c1 = timed([binary, "run", scenario, "--out", os.path.join(tmp, f"{label}.rrd")])
                r["wall"].append(w1 / w0)
                r["cpu"].append(c1 / c0)
                r["plain_cpu"].append(c0)
                r["rec_cpu"].append(c1)
    # The unrecorded runs of every build run the same code path: their pooled median is the steadier denominator.
    pooled = statistics.median([c for r in results.values() for c in r["plain_cpu"]]) if not args.bench else 0
    for label, r in results.items():
        if args.bench:
            print(f"{label:12s} bench recording ratio {spread(r['wall'])}, {len(r['wall'])} bench runs")
        else:
            recorded = statistics.median(r["rec_cpu"])
            print(f"{label:12s} wall {spread(r['wall'])}  CPU {spread(r['cpu'])}  recorded CPU {1e3 * recorded:.1f} ms "
                  f"= {recorded / pooled:.2f}× the pooled unrecorded {1e3 * pooled:.1f} ms "
                  f"(own {1e3 * statistics.median(r['plain_cpu']):.1f} ms; {len(r['wall'])} pairs)")


if __name__ == "__main__":
    main()
