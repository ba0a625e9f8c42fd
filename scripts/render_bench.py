#!/usr/bin/env python3
"""Render the benchmark JSON of scripts/bench.sh into benchmarks/RESULTS.md.

Usage: render_bench.py KKT_JSON DYNAMICS_JSON OUT_MD --cpu MODEL --cores N
                       [--date D] [--repetitions R] [--compiler TEXT]

Standard library only. Times are CPU times (the machine is shared; CPU time is the less
disturbed of the two clocks); with --benchmark_repetitions the median aggregate is used.
"""
import argparse
import json
import statistics
from collections import OrderedDict, defaultdict

SOLVES = ["ldl_solve", "ldl_refactor_solve", "dense_ldlt_solve", "schur_llt_solve", "map_solve", "auto_solve"]
FULL = ["ldl_solve_full", "map_solve_full", "auto_solve_full"]
SETUP = ["symbolic", "numeric", "dense_ldlt_factor", "schur_llt_factor", "map_build"]
BATCH = ["batch_ldl", "batch_dense_ldlt", "batch_schur_llt", "batch_map"]
DENSE_SOLVES = ["dense_ldlt_solve", "schur_llt_solve", "map_solve"]
PAPER_BOX = "nezhadali2015-9speed"
TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def load(path):
    """name -> record (median aggregate when present, else the single run)."""
    with open(path) as f:
        doc = json.load(f)
    runs = OrderedDict()
    medians = {}
    for b in doc["benchmarks"]:
        base = b.get("run_name", b["name"])
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                medians[base] = b
            continue
        runs.setdefault(base, b)
    for base, b in medians.items():
        runs[base] = b
    out = OrderedDict()
    for base, b in runs.items():
        key = base.split("/min_time:")[0]
        out[key] = b
    return doc.get("context", {}), out


def cpu_ns(b):
    return b["cpu_time"] * TO_NS[b.get("time_unit", "ns")]


def per_rhs(b):
    return cpu_ns(b) / b.get("rhs_per_iter", 1.0)


def fmt(ns):
    if ns is None:
        return "–"
    if ns < 100:
        return f"{ns:.1f}"
    if ns < 1e5:
        return f"{ns:,.0f}"
    if ns < 1e8:
        return f"{ns / 1e3:,.0f} µs"
    return f"{ns / 1e9:.2f} s"


def ratio(a, b):
    return f"{a / b:.1f}×" if a and b else "–"


class Kkt:
    def __init__(self, records):
        # (box, phase) -> method -> record, in registration order
        self.phases = OrderedDict()
        for name, b in records.items():
            parts = name.split("/")
            if len(parts) != 4 or parts[0] != "kkt":
                continue
            _, box, phase, method = parts
            self.phases.setdefault((box, phase), {})[method] = b

    def value(self, key, method):
        b = self.phases.get(key, {}).get(method)
        if b is None or b.get("error_occurred"):
            return None
        return per_rhs(b)

    def counter(self, key, name):
        for b in self.phases[key].values():
            if name in b:
                return b[name]
        return None

    def boxes(self):
        seen = OrderedDict()
        for box, _ in self.phases:
            seen[box] = True
        return list(seen)

    def real_boxes(self):
        return [b for b in self.boxes() if not b.startswith("chain")]

    def chains(self):
        return sorted({int(b[5:]) for b in self.boxes() if b.startswith("chain")})

    def auto_dense(self, key):
        return self.counter(key, "auto_is_dense_map") == 1


def solve_table(kkt, keys, label_of, lines):
    lines.append("| phase | KKT size | (a) LDL' reuse | (b) refactor + solve | (c) dense LDLT | (c) Schur LLT | (d) dense map | automatic | choice | (b)/(a) | (b)/automatic |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|")
    for key in keys:
        v = {m: kkt.value(key, m) for m in SOLVES}
        lines.append(
            f"| {label_of(key)} | {int(kkt.counter(key, 'kkt_size'))} | "
            + " | ".join(fmt(v[m]) for m in SOLVES)
            + f" | {'dense map' if kkt.auto_dense(key) else 'sparse LDL'}"
            + f" | {ratio(v['ldl_refactor_solve'], v['ldl_solve'])} | {ratio(v['ldl_refactor_solve'], v['auto_solve'])} |")


def crossover(kkt, phase, fast_dense, sparse_method):
    """Smallest chain size n from which `sparse_method` beats `fast_dense` (a list of methods)
    at every larger measured size too; returns (n_last_dense_win, n_first_sparse_win)."""
    sizes = kkt.chains()
    wins = []
    for n in sizes:
        key = (f"chain{n}", phase)
        if key not in kkt.phases:
            continue
        ldl = kkt.value(key, sparse_method)
        dense = [kkt.value(key, m) for m in fast_dense]
        dense = [d for d in dense if d is not None]
        if ldl is None or not dense:
            continue
        wins.append((n, ldl < min(dense)))
    first_sparse = None
    for i, (n, sparse_wins) in enumerate(wins):
        if all(w for _, w in wins[i:]):
            first_sparse = n
            break
    last_dense = None
    for n, sparse_wins in wins:
        if not sparse_wins and (first_sparse is None or n < first_sparse):
            last_dense = n
    return last_dense, first_sparse


def render(kkt_path, dyn_path, out_path, cpu, cores, date, repetitions, compiler):
    kkt_ctx, kkt_records = load(kkt_path)
    _, dyn_records = load(dyn_path)
    kkt = Kkt(kkt_records)
    L = []
    L.append("# Benchmark results")
    L.append("")
    import os
    L.append("Written by `scripts/bench.sh` (rendered by `scripts/render_bench.py` from the JSON in")
    L.append(f"`{os.path.dirname(kkt_path) or '.'}/`). Do not edit by hand; rerun the script.")
    L.append("")
    L.append("## Machine")
    L.append("")
    L.append(f"- CPU: {cpu}, {cores} cores (shared with other jobs while this ran)")
    L.append(f"- date: {kkt_ctx.get('date', date) if kkt_ctx else date} (start of the KKT run)")
    if compiler:
        L.append(f"- compiler: {compiler}; Release (-O3 -DNDEBUG), no -march flags (SSE2 baseline)")
    if kkt_ctx:
        L.append(f"- Google Benchmark context: {kkt_ctx.get('num_cpus', '?')} CPUs at "
                 f"{kkt_ctx.get('mhz_per_cpu', '?')} MHz, load average "
                 f"{', '.join(f'{x:.2f}' for x in kkt_ctx.get('load_avg', []))} at the start of the KKT run; "
                 f"library build type reported by libbenchmark: {kkt_ctx.get('library_build_type', '?')} "
                 "(Debian's package; it concerns the harness, not atshift, which is built Release, -O3)")
    L.append(f"- times are CPU time per right-hand side, in ns unless marked; "
             + (f"median of {repetitions} repetitions" if repetitions > 1 else "one repetition")
             + "; differences under about 10 % are within the noise of this shared machine")
    L.append("")

    # ---- target ----
    paper = [k for k in kkt.phases if k[0] == PAPER_BOX]
    L.append("## Target: reusing the factorisation ≥ 10× faster per solve than refactorising (paper's box)")
    L.append("")
    if paper:
        r_ldl = [kkt.value(k, "ldl_refactor_solve") / kkt.value(k, "ldl_solve") for k in paper]
        r_auto = [kkt.value(k, "ldl_refactor_solve") / kkt.value(k, "auto_solve") for k in paper]
        r_map = [kkt.value(k, "ldl_refactor_solve") / kkt.value(k, "map_solve") for k in paper]
        def summary(rs):
            return f"min {min(rs):.2f}×, median {statistics.median(rs):.1f}×, max {max(rs):.1f}×"
        L.append(f"Over the {len(paper)} phases of `{PAPER_BOX}` (9 gears, 8 upshift inertia phases), "
                 "refactorise-and-solve (b) against:")
        L.append("")
        L.append(f"- (a) the SuiteSparse LDL' solve reusing the factorisation: {summary(r_ldl)} — "
                 + ("**met**" if min(r_ldl) >= 10 else "**not met**") + ".")
        L.append(f"- `ReducedGearbox::solve` with the automatic choice (the dense map here): {summary(r_auto)} — "
                 + ("**met in every phase**" if min(r_auto) >= 10 else
                    f"**met in {sum(r >= 10 for r in r_auto)} of {len(r_auto)} phases**") + ".")
        L.append(f"- (d) the dense map forced: {summary(r_map)}.")
        L.append("")
        sizes = sorted({int(kkt.counter(k, "kkt_size")) for k in paper})
        nnz = sorted({int(kkt.counter(k, "factor_nnz")) for k in paper})
        numeric = [kkt.value(k, "numeric") / kkt.value(k, "ldl_solve") for k in paper]
        L.append(f"Why (a) alone cannot reach 10× on this box: its KKT matrices have {sizes[0]}–{sizes[-1]} rows "
                 f"and their L factors {nnz[0]}–{nnz[-1]} entries, so LDL's numeric factorisation costs only "
                 f"{min(numeric):.1f}–{max(numeric):.1f} times a solve (both are a few passes over the same "
                 "handful of entries). The factorisation is reused best by applying it once per input "
                 "column when the phase is built: the dense map, which the automatic choice takes here.")
        L.append("")
        gears = [r for k, r in zip(paper, r_auto) if k[1].startswith("gear")]
        shifts = [r for k, r in zip(paper, r_auto) if k[1].startswith("shift")]
        L.append(f"The margin differs by phase: {min(gears):.1f}–{max(gears):.1f}× in the gears (two nonzero "
                 f"torques), {min(shifts):.1f}–{max(shifts):.1f}× in the upshift phases (four to six). "
                 "In the shifts it is thin: with this machine's noise a rerun can put one of them on "
                 "either side of 10×.")
        L.append("")

    # ---- automatic choice ----
    L.append("## The automatic choice (`ReducedGearbox::solveMethod()`)")
    L.append("")
    L.append("`KktSolveMethod::Automatic` picks the dense map when it is no slower than the sparse "
             "LDL' solve even with every free torque nonzero (the worst case for the map); the rule "
             "and its constants are in `lib/atshift/gearbox/reduced_gearbox.hpp`. Check against the measurements, "
             "every phase of every gearbox file and of the synthetic chains:")
    L.append("")
    L.append("| phases | inputs | phases | choice within 5 % of the faster of (a), (d) | worst ratio chosen/faster |")
    L.append("|---|---|---:|---:|---:|")
    groups = (("gearbox files", [k for k in kkt.phases if not k[0].startswith("chain")]),
              ("synthetic chains", [k for k in kkt.phases if k[0].startswith("chain")]))
    for group, keys in groups:
        for label, ldl_m, map_m in (("realistic", "ldl_solve", "map_solve"),
                                     ("every free torque nonzero", "ldl_solve_full", "map_solve_full")):
            right = total = 0
            worst = 1.0
            for key in keys:
                a = kkt.value(key, ldl_m)
                d = kkt.value(key, map_m)
                if a is None or d is None:
                    continue
                total += 1
                chosen, other = (d, a) if kkt.auto_dense(key) else (a, d)
                right += chosen <= 1.05 * other
                worst = max(worst, chosen / other)
            L.append(f"| {group} | {label} | {total} | {right} | {worst:.2f} |")
    L.append("")
    dense_keys = [k for k in kkt.phases if kkt.auto_dense(k)]
    sparse_keys = [k for k in kkt.phases if not kkt.auto_dense(k)]
    real = [k for k in kkt.phases if not k[0].startswith("chain")]
    chain_dense = [int(kkt.counter(k, "kkt_size")) for k in dense_keys if k[0].startswith("chain")]
    chain_sparse = [int(kkt.counter(k, "kkt_size")) for k in sparse_keys if k[0].startswith("chain")]
    real_dense = sum(kkt.auto_dense(k) for k in real)
    L.append(f"The rule chose the dense map for {real_dense} of the {len(real)} gearbox-file phases and, "
             f"among the chains, for KKT sizes {min(chain_dense) if chain_dense else '–'}–{max(chain_dense) if chain_dense else '–'}; "
             f"sparse LDL' for {len(sparse_keys) - len(chain_sparse)} gearbox-file phases and for chains of KKT size "
             f"{min(chain_sparse) if chain_sparse else '–'} and up. "
             "With realistic inputs (two to six nonzero torques) the zero-skipping map is faster than "
             "LDL' at every size measured, so for large chains the worst-case rule gives up speed for "
             "memory: the map has (r+m)·free entries (64 MB for 2000 sets), the LDL' factor O(r+m). "
             "A caller that knows its inputs are few can force `KktSolveMethod::DenseMap`.")
    L.append("")
    L.append("(Within 5 %: timing noise on the shared machine is of that order.)")
    L.append("")

    # ---- crossover ----
    L.append("## Crossover: where sparse LDL' beats dense")
    L.append("")
    L.append("Synthetic chains (`makePlanetaryChain(n)`, KKT size 2n+1 in a gear, 2n+2 in a shift). "
             "Sparse wins from the size given on, at every larger size measured:")
    L.append("")
    L.append("| phase | right-hand sides | against | last n where dense wins | sparse LDL' wins from n |")
    L.append("|---|---|---|---:|---:|")
    for phase in ("gear1", "shift1-2"):
        for mode in ("realistic", "all free nonzero", "batches of 100"):
            if mode == "batches of 100":
                sparse_method = "batch_ldl"
                rows = (("dense LDLT (c)", ["batch_dense_ldlt"]), ("Schur LLT (c)", ["batch_schur_llt"]),
                        ("dense map (d)", ["batch_map"]))
            else:
                full = mode != "realistic"
                sparse_method = "ldl_solve_full" if full else "ldl_solve"
                rows = (("dense LDLT (c)", ["dense_ldlt_solve"]), ("Schur LLT (c)", ["schur_llt_solve"]),
                        ("dense map (d)", ["map_solve_full" if full else "map_solve"]))
            for against, methods in rows:
                last, first = crossover(kkt, phase, methods, sparse_method)
                def size(n):
                    return f"{n} (KKT {int(kkt.counter((f'chain{n}', phase), 'kkt_size'))})"
                L.append(f"| {phase} | {mode} | {against} | "
                         f"{size(last) if last is not None else 'none'} | "
                         f"{size(first) if first is not None else 'not within the sizes run'} |")
    L.append("")
    L.append("Single right-hand sides: the sparse LDL' solve beats both dense factorisations at every "
             "size, even a 3×3 KKT matrix, because a dense solve does O(N²) work with Eigen's "
             "general kernels where LDL' touches a few entries per row. Only the dense map, which "
             "does no elimination at solve time, beats it on small phases. In batches of 100 the "
             "blocked dense kernels amortise better, so the crossovers move to larger sizes.")
    L.append("")

    # ---- real gearboxes ----
    L.append("## Solve per right-hand side, gearbox files (ns)")
    L.append("")
    L.append("(a) `ReducedGearbox::solve` with SuiteSparse LDL' reusing the factorisation; (b) numeric "
             "refactorisation before each solve; (c) Eigen dense LDLT of the KKT matrix, and LLT of the "
             "Schur complement K_r'·I_r⁻¹·K_r; (d) `ReducedGearbox::solve` with the precomputed dense map; "
             "automatic: `ReducedGearbox::solve` as built by default. Realistic inputs: turbine torque, "
             "final-drive load and slipping torques vary, open elements carry none.")
    L.append("")
    for box in kkt.real_boxes():
        L.append(f"### {box}")
        L.append("")
        solve_table(kkt, [k for k in kkt.phases if k[0] == box], lambda k: k[1], L)
        L.append("")

    # ---- chains ----
    L.append("## Solve per right-hand side, synthetic chains (ns)")
    L.append("")
    for phase in ("gear1", "shift1-2"):
        L.append(f"### {phase}")
        L.append("")
        keys = [(f"chain{n}", phase) for n in kkt.chains() if (f"chain{n}", phase) in kkt.phases]
        solve_table(kkt, keys, lambda k: f"n = {k[0][5:]}", L)
        L.append("")
    L.append("### Worst-case inputs (every free torque nonzero), gear1 and shift1-2")
    L.append("")
    L.append("| phase | n | KKT size | free torques | L nonzeros | (a) LDL' | (d) dense map | automatic | choice |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|---|")
    for phase in ("gear1", "shift1-2"):
        for n in kkt.chains():
            key = (f"chain{n}", phase)
            if key not in kkt.phases:
                continue
            L.append(f"| {phase} | {n} | {int(kkt.counter(key, 'kkt_size'))} | {int(kkt.counter(key, 'free_torques'))} | "
                     f"{int(kkt.counter(key, 'factor_nnz'))} | "
                     + " | ".join(fmt(kkt.value(key, m)) for m in FULL)
                     + f" | {'dense map' if kkt.auto_dense(key) else 'sparse LDL'} |")
    L.append("")

    # ---- set-up ----
    L.append("## Set-up costs (ns per call)")
    L.append("")
    L.append("Symbolic analysis (CAMD ordering and LDL's elimination tree), numeric LDL' "
             "factorisation, dense LDLT factorisation, forming and factorising the Schur complement, "
             "and building the dense map (one LDL' solve per free torque).")
    L.append("")
    L.append("| gearbox | phase | KKT size | symbolic | numeric | dense LDLT | Schur LLT | dense map |")
    L.append("|---|---|---:|---:|---:|---:|---:|---:|")
    setup_keys = [k for k in kkt.phases if k[0] in kkt.real_boxes() and k[1] in ("gear1", "shift1-2")]
    setup_keys += [k for k in kkt.phases if k[0].startswith("chain") and k[1] == "gear1"]
    for key in setup_keys:
        L.append(f"| {key[0]} | {key[1]} | {int(kkt.counter(key, 'kkt_size'))} | "
                 + " | ".join(fmt(kkt.value(key, m)) for m in SETUP) + " |")
    L.append("")

    # ---- batch ----
    L.append("## 100 right-hand sides at once (ns per right-hand side)")
    L.append("")
    L.append("Right-hand sides of 100 time nodes: kappa_r·T as one sparse-times-dense product, then "
             "LDL' column by column, Eigen's blocked triangular solves for LDLT and LLT, and one "
             "matrix product for the map (every free torque gathered, zeros included). "
             "Heap allocations per batch in brackets where Eigen's blocked kernels take workspace.")
    L.append("")
    L.append("| gearbox | phase | KKT size | (a) single | LDL' batch | dense LDLT batch | Schur LLT batch | map batch |")
    L.append("|---|---|---:|---:|---:|---:|---:|---:|")
    for key in setup_keys + [k for k in kkt.phases if k[0].startswith("chain") and k[1] == "shift1-2"]:
        cells = []
        for m in BATCH:
            b = kkt.phases[key].get(m)
            v = kkt.value(key, m)
            extra = ""
            if b is not None and b.get("heap_allocs_per_iter", 0) > 0:
                extra = f" [{b['heap_allocs_per_iter']:.0f}]"
            cells.append(fmt(v) + extra)
        L.append(f"| {key[0]} | {key[1]} | {int(kkt.counter(key, 'kkt_size'))} | {fmt(kkt.value(key, 'ldl_solve'))} | "
                 + " | ".join(cells) + " |")
    L.append("")

    # ---- dynamics ----
    L.append("## Powertrain dynamics, reference powertrain `a40g-hauler.yaml` (ns per call)")
    L.append("")
    L.append("`PowertrainDynamics::calc`, `calcDiff` (values and Jacobian) and `calcHessian` ("
             "the Hessian of w'[f; y], without the values). Heap allocations inside the timed loops (malloc and operator "
             "new, counted in the binary): a benchmark that allocated fails.")
    L.append("")
    L.append("| phase | nx | nu | ny | calc | calcDiff | calcHessian | heap allocations |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|")
    dyn = OrderedDict()
    for name, b in dyn_records.items():
        parts = name.split("/")
        if len(parts) != 4 or parts[0] != "dynamics":
            continue
        dyn.setdefault(parts[2], {})[parts[3]] = b
    for phase, methods in dyn.items():
        anyb = next(iter(methods.values()))
        allocs = sum(b.get("heap_allocs_per_iter", 0) + b.get("operator_new_per_iter", 0) for b in methods.values())
        errors = [m for m, b in methods.items() if b.get("error_occurred")]
        cells = [fmt(cpu_ns(methods[m])) if m in methods and not methods[m].get("error_occurred") else "FAILED"
                 for m in ("calc", "calcDiff", "calcHessian")]
        L.append(f"| {phase} | {int(anyb.get('nx', 0))} | {int(anyb.get('nu', 0))} | {int(anyb.get('ny', 0))} | "
                 + " | ".join(cells) + f" | {'none' if allocs == 0 and not errors else 'ALLOCATED: ' + ', '.join(errors)} |")
    L.append("")
    with open(out_path, "w") as f:
        f.write("\n".join(L))


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("kkt")
    parser.add_argument("dynamics")
    parser.add_argument("out")
    parser.add_argument("--cpu", required=True)
    parser.add_argument("--cores", required=True)
    parser.add_argument("--date", default="")
    parser.add_argument("--repetitions", type=int, default=1)
    parser.add_argument("--compiler", default="")
    args = parser.parse_args()
    render(args.kkt, args.dynamics, args.out, args.cpu, args.cores, args.date, args.repetitions, args.compiler)


if __name__ == "__main__":
    main()
