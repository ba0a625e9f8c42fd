#!/usr/bin/env python3
"""Shift-map benchmarks (issue 14): runs `atshift map` on the reference powertrain and writes the
"Shift maps" section of benchmarks/RESULTS.md (between <!-- map:begin --> and <!-- map:end -->).

  python3 scripts/bench_map.py [--build build] [--results benchmarks/RESULTS.md]

Measured, never asserted: the reference sweep's 80 problems (8 upshifts x 5 speeds x min T and
the end of the front) with one worker and with two (wall time, parallel efficiency, peak RSS of a
worker), and min T over the upshifts at 15 speeds with the continuation and without (--cold):
the iterations of warm-started cells against cold ones, and the spread of min T's iterations;
and the 80 problems under `mpirun -np 2` where Open MPI's mpirun is installed.
About 8 minutes on 2 cores. Standard library only.
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_map(cli, args, out, launcher=()):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    done = subprocess.run([*launcher, cli, "map", os.path.join(ROOT, "gearboxes/a40g-hauler.yaml"), *args, "--out", out],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"bench_map: atshift map {' '.join(args)} exited {done.returncode}: {done.stderr.strip()}")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    rows = []
    with open(os.path.join(out, "map.csv")) as f:
        header = f.readline().rstrip("\n").split(",")
        for line in f:
            rows.append(dict(zip(header, line.rstrip("\n").split(","))))
    return {"wall": wall, "cpu": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
            "maxrss_mb": after.ru_maxrss / 1024.0, "summary": summary, "rows": rows}


def min_time_iterations(rows, start=None):
    return [int(r["iterations"]) for r in rows
            if r["objective"] == "min-time" and r["status"] == "optimal" and (start is None or r["start"] == start)]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--results", default=os.path.join(ROOT, "benchmarks/RESULTS.md"))
    a = parser.parse_args()
    cli = os.path.join(a.build, "apps/atshift")
    tmp = tempfile.mkdtemp(prefix="atshift-bench-map-")
    ref = {j: run_map(cli, ["--jobs", str(j)], os.path.join(tmp, f"ref-{j}")) for j in (1, 2)}
    same = open(os.path.join(tmp, "ref-1/map.csv")).read() == open(os.path.join(tmp, "ref-2/map.csv")).read()
    # Under mpirun -np 2 (where Open MPI's mpirun is installed): rank 0 keeps the books and solves
    # in one local worker, rank 1 solves in-process: two solvers, as --jobs 2.
    mpirun = shutil.which("mpirun")
    mpi = None
    if mpirun:
        env = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1", "OMPI_MCA_btl": "self,vader,tcp",
               "OMPI_MCA_btl_base_warn_component_unused": "0"}
        os.environ.update(env)
        mpi = run_map(cli, [], os.path.join(tmp, "ref-mpi"), (mpirun, "--oversubscribe", "-np", "2"))
        same_mpi = open(os.path.join(tmp, "ref-1/map.csv")).read() == open(os.path.join(tmp, "ref-mpi/map.csv")).read()
    dense = run_map(cli, ["--objectives", "min-time", "--speeds", "15", "--jobs", "2"], os.path.join(tmp, "dense"))
    cold = run_map(cli, ["--objectives", "min-time", "--speeds", "15", "--jobs", "2", "--cold"],
                   os.path.join(tmp, "dense-cold"))
    problems = ref[1]["summary"]["problems"]
    efficiency = ref[1]["wall"] / (2 * ref[2]["wall"])
    warm_its = min_time_iterations(dense["rows"], "warm")
    cold_its = min_time_iterations(cold["rows"])
    all_dense = min_time_iterations(dense["rows"])
    ref_its = min_time_iterations(ref[1]["rows"])
    # Solver CPU by objective and by chain, from the one-worker run's timings.csv (rows in map.csv's order).
    by_objective, by_chain = {}, {}
    with open(os.path.join(tmp, "ref-1/timings.csv")) as f:
        f.readline()
        for line, row in zip(f, ref[1]["rows"]):
            cpu = float(line.rstrip("\n").split(",")[4])
            by_objective[row["objective"]] = by_objective.get(row["objective"], 0.0) + cpu
            by_chain[row["shift"]] = by_chain.get(row["shift"], 0.0) + cpu
    total_cpu = sum(by_chain.values())
    longest_chain = max(by_chain, key=by_chain.get)
    med = statistics.median
    p95 = lambda v: sorted(v)[max(0, -(-95 * len(v) // 100) - 1)]
    statuses = lambda s: ", ".join(f"{k} {v}" for k, v in sorted(s["summary"]["statuses"].items()))
    lines = [
        "<!-- map:begin -->",
        "## Shift maps (issue 14)",
        "",
        f"`python3 scripts/bench_map.py`, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
        f"{os.cpu_count()} cores. `atshift map gearboxes/a40g-hauler.yaml`, Release.",
        "",
        "The reference sweep's problems (8 upshifts x 5 speeds x min T and the end of the front):",
        "",
        "| workers | problems | wall [s] | solver CPU [s] | problems per core-second | peak RSS of a process [MB] |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for j in (1, 2):
        r = ref[j]
        lines.append(f"| {j} | {problems} | {r['wall']:.1f} | {r['summary']['solver_cpu_time_s']:.1f} | "
                     f"{problems / (j * r['wall']):.3f} | {r['maxrss_mb']:.0f} |")
    if mpi:
        lines.append(f"| 2 (`mpirun -np 2`) | {problems} | {mpi['wall']:.1f} | {mpi['summary']['solver_cpu_time_s']:.1f} | "
                     f"{problems / (2 * mpi['wall']):.3f} | {mpi['maxrss_mb']:.0f} |")
    lines += [
        "",
        f"- Statuses: {statuses(ref[1])}. The tables of 1 and 2 workers are {'identical' if same else 'DIFFERENT'}"
        + (f", and under `mpirun -np 2` {'identical' if same_mpi else 'DIFFERENT'}." if mpi else "."),
        f"- Parallel efficiency from 1 to 2 workers: {100 * efficiency:.0f} % (target >= 90 %)"
        + (f"; under `mpirun -np 2`: {100 * ref[1]['wall'] / (2 * mpi['wall']):.0f} %." if mpi else
           "; `mpirun` is not installed, so not measured under MPI."),
        f"- Target: the 80 problems in at most 15 s with 2 workers: {ref[2]['wall']:.1f} s, "
        f"{'met' if ref[2]['wall'] <= 15 else 'not met'}.",
        f"- min T's iterations over these cells: median {med(ref_its):g}, p95 {p95(ref_its)} "
        f"({p95(ref_its) / med(ref_its):.1f}x the median; target <= 3x).",
        "- Solver CPU by objective: " + ", ".join(f"{k} {v:.1f} s" for k, v in sorted(by_objective.items())) +
        f"; by chain: " + ", ".join(f"{k} {v:.1f} s" for k, v in by_chain.items()) +
        f". The longest chain, {longest_chain}, is {100 * by_chain[longest_chain] / total_cpu:.0f} % of the work "
        "(a chain is the unit of work: above 50 % it alone would bound the time with 2 workers).",
        "- Since commit 891c295 (2026-12-24) a warm start's duration bound admits 3x the start's duration (docs/model.md §20): "
        "before it 7-8 at 8.7 km/h failed its warm start and took 17.7 s through the cold ladder, and the 80 problems "
        "took 82.8 s with one worker and 51.3 s with two (81 % efficiency).",
        "- The end of the front is one jerk-bounded min T per cell, or at a jerk floor a min A with the duration free "
        "and a jerk-bounded min T (docs/model.md §16). With the bisection over min-A solves before it (commit "
        "3d7b8e4, 2026-12-23) the same 80 problems took 223.7 s with one worker and 142.5 s with two.",
        "",
        "Min T over the upshifts at 15 speeds (120 problems), each chain from its highest speed down:",
        "",
        "| start | cells | median iterations | p95 | wall with 2 workers [s] |",
        "|---|---:|---:|---:|---:|",
        f"| warm (from the neighbour) | {len(warm_its)} | {med(warm_its):g} | {p95(warm_its)} | {dense['wall']:.1f} (whole map) |",
        f"| cold (`--cold`, every cell from nothing) | {len(cold_its)} | {med(cold_its):g} | {p95(cold_its)} | {cold['wall']:.1f} |",
        "",
        f"- Warm-started cells take {med(warm_its) / med(cold_its):.2f}x the median iterations of cold ones (target <= 0.5). "
        f"Statuses with the continuation: {statuses(dense)}; without: {statuses(cold)}.",
        f"- min T's iterations over the whole map with the continuation: median {med(all_dense):g}, p95 {p95(all_dense)} "
        f"({p95(all_dense) / med(all_dense):.1f}x).",
        "<!-- map:end -->",
    ]
    section = "\n".join(lines) + "\n"
    text = open(a.results).read()
    if "<!-- map:begin -->" in text:
        begin, end = text.index("<!-- map:begin -->"), text.index("<!-- map:end -->") + len("<!-- map:end -->\n")
        text = text[:begin] + section + text[end:]
    else:
        text = text.rstrip("\n") + "\n\n" + section
    open(a.results, "w").write(text)
    print(section)


if __name__ == "__main__":
    main()
