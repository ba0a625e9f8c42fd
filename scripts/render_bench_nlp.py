#!/usr/bin/env python3
"""Write the NLP and whole-solve section of benchmarks/RESULTS.md: it replaces the section if
the file has one (keeping the sections after it), else it is appended (after render_bench.py
has written the rest).

Usage: render_bench_nlp.py NLP_JSON PROCESS_SECONDS_FILE OUT_MD

NLP_JSON is atshift_bench_nlp's --benchmark_format=json output; PROCESS_SECONDS_FILE holds
one wall time per line of the whole `atshift optimize` process (load, build, solve, write;
1-2 min T, N = 50, M = 4, no plots). The targets are the issue's, against an independent
CasADi implementation of the same problem (SX, expanded, exact Hessian, N = 50, M = 4):
1.8 s of solve time for 72 Ipopt iterations, about 80 % of it in the model and derivatives.
Standard library only.
"""
import json
import statistics
import sys

CASADI_SOLVE_S = 1.8
CASADI_ITERATIONS = 72
CASADI_MODEL_SHARE = 0.8
SECTION = "## NLP callbacks and whole solves (1-2 min T, reference powertrain)"


def ipoptPerIteration(b):
    """Ipopt's own time (linear algebra and the rest) per iteration [ms]."""
    return 1e3 * (b["solve_s"] - b["callback_s"]) / max(1.0, b["iterations"])


def main():
    nlp_path, process_path, out_path = sys.argv[1:4]
    with open(nlp_path) as f:
        doc = json.load(f)
    runs = {}
    for b in doc["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        runs[b.get("run_name", b["name"]).split("/iterations:")[0]] = b
    with open(process_path) as f:
        process = [float(line) for line in f if line.strip()]
    L = ["", SECTION, ""]
    ctx = doc.get("context", {})
    L += [f"Run {ctx.get('date', 'at an unknown date')} on {ctx.get('num_cpus', '?')} CPUs at "
          f"{ctx.get('mhz_per_cpu', '?')} MHz, load average {', '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))} "
          "at the start; one solve per N, so single runs on a shared machine.", ""]
    L.append("| N | Ipopt iterations | solve [s] | callbacks [s] | callback share | callbacks per iteration [ms] | "
             "Ipopt's own time per iteration [ms] | peak RSS [MB] |")
    L.append("|---:|---:|---:|---:|---:|---:|---:|---:|")
    solve = {}
    for name, b in runs.items():
        if not name.startswith("BM_MinTimeSolve/"):
            continue
        n = int(name.split("/")[1])
        solve[n] = b
        L.append(f"| {n} | {b['iterations']:.0f} | {b['solve_s']:.3f} | {b['callback_s']:.3f} | {100 * b['callback_share']:.0f} % | "
                 f"{b['callback_ms_per_iteration']:.2f} | {ipoptPerIteration(b):.2f} | {b['peak_rss_MB']:.0f} |")
    L.append("")
    for name, b in runs.items():
        if name.startswith("BM_CallbacksPerIteration/"):
            L.append(f"- One iteration's callbacks (f, ∇f, g, J, ∇²L at a new point), N = {name.split('/')[1]}: "
                     f"{b['cpu_time']:.2f} {b['time_unit']} ({b['variables']:.0f} variables, {b['constraints']:.0f} constraints).")
        if name.startswith("BM_TradeOffFront"):
            L.append(f"- The 8-point trade-off front (min T, end, 6 min-A points): {b['real_time'] / 1e3:.2f} s, "
                     f"{b['iterations']:.0f} Ipopt iterations in all.")
    actuated = runs.get("BM_ActuatedMinTimeSolve")
    if actuated and 50 in solve:
        t = solve[50]
        a = actuated
        ratio = a.get("total_solve_s", a["solve_s"]) / t["solve_s"]
        L += ["", "Under pressure control (issue 13), the 1-2 on `a40g-hauler-actuated.yaml`: min T over the fill, torque "
              "and inertia phases (10 + 20 + 50 intervals, M = 4), beside the torque-controlled min T at N = 50:", ""]
        L.append("| problem | intervals | Ipopt iterations | solve [s] | callback share | callbacks per iteration [ms] | "
                 "Ipopt's own time per iteration [ms] |")
        L.append("|---|---:|---:|---:|---:|---:|---:|")
        L.append(f"| torque-controlled | 50 | {t['iterations']:.0f} | {t['solve_s']:.3f} | {100 * t['callback_share']:.0f} % | "
                 f"{t['callback_ms_per_iteration']:.2f} | {ipoptPerIteration(t):.2f} |")
        L.append(f"| pressure-controlled | {a['intervals']:.0f} | {a['iterations']:.0f} | {a['solve_s']:.3f} | "
                 f"{100 * a['callback_share']:.0f} % | {a['callback_ms_per_iteration']:.2f} | {ipoptPerIteration(a):.2f} |")
        L.append("")
        L.append(f"- Target: the actuated solve at most 3× the torque-controlled one: {ratio:.1f}×, "
                 f"{'met' if ratio <= 3 else 'not met'} (iterations {a['iterations'] / t['iterations']:.1f}×, "
                 f"time per iteration {(a['solve_s'] / a['iterations']) / (t['solve_s'] / t['iterations']):.1f}×; "
                 f"{a.get('attempts', 1):.0f} attempt(s), {a.get('total_iterations', a['iterations']):.0f} iterations in all). "
                 f"The wall time of the benchmark, {a['real_time'] / 1e3:.2f} s, includes the torque-controlled min T "
                 "that starts it.")
    shifts = [(name, b) for name, b in runs.items() if name.startswith("BM_ActuatedMinTimeShifts/")]
    if shifts:
        L += ["", "Min T under pressure control on eight shifts of the actuated hauler at road load "
              "(ActuatedShiftOptimizer::minTime: the monotone barrier update, then the adaptive one if it fails):", ""]
        L.append("| shift | converged | attempts | Ipopt iterations (all attempts) | solve [s] | duration [s] | "
                 "torque-controlled [s] |")
        L.append("|---|---|---:|---:|---:|---:|---:|")
        for name, b in sorted(shifts, key=lambda nb: int(nb[0].split("/")[1])):
            L.append(f"| {b.get('label', name)} | {'yes' if b['converged'] else 'no'} | {b['attempts']:.0f} | "
                     f"{b['total_iterations']:.0f} | {b['total_solve_s']:.2f} | {b['duration_s']:.5f} | "
                     f"{b['torque_controlled_s']:.5f} |")
        solved = sum(1 for _, b in shifts if b["converged"])
        L.append("")
        L.append(f"- {solved} of {len(shifts)} converged, {sum(b['total_iterations'] for _, b in shifts):.0f} iterations "
                 f"and {sum(b['total_solve_s'] for _, b in shifts):.1f} s of solves in all.")
    casadi_callback_ms = 1e3 * CASADI_SOLVE_S * CASADI_MODEL_SHARE / CASADI_ITERATIONS
    L += ["", "Targets (CasADi reference: 1.8 s solve, 72 iterations, 80 % in the model):", ""]
    L.append("| target | measured | met |")
    L.append("|---|---|---|")
    if process:
        p = statistics.median(process)
        L.append(f"| whole process ≥ 3× faster than 1.8 s (≤ 0.60 s) | {p:.3f} s median of {len(process)} runs, {CASADI_SOLVE_S / p:.1f}× | "
                 f"{'yes' if CASADI_SOLVE_S / p >= 3 else 'no'} |")
    if 50 in solve:
        c = solve[50]["callback_ms_per_iteration"]
        L.append(f"| callbacks per iteration ≥ 5× cheaper (≤ {casadi_callback_ms / 5:.1f} ms) | {c:.2f} ms at N = 50, "
                 f"{casadi_callback_ms / c:.1f}× | {'yes' if casadi_callback_ms / c >= 5 else 'no'} |")
    if 100 in solve:
        share = solve[100]["callback_share"]
        L.append(f"| callbacks ≤ 10 % of the solve at N = 100 | {100 * share:.0f} % | {'yes' if share <= 0.10 else 'no, by ' + f'{share / 0.10:.1f}×'} |")
    if 100 in solve and 800 in solve:
        r = solve[800]["solve_s"] / solve[100]["solve_s"]
        L.append(f"| time(800)/time(100) ≤ 10 with similar iterations | {r:.1f} ({solve[800]['iterations']:.0f} against "
                 f"{solve[100]['iterations']:.0f} iterations) | {'yes' if r <= 10 else 'no, by ' + f'{r / 10:.1f}×'} |")
    if 100 in solve and 800 in solve:
        a, b = solve[100], solve[800]
        L.append(f"| (the same, factored) | iterations {b['iterations'] / a['iterations']:.2f}×, Ipopt's own time per "
                 f"iteration {ipoptPerIteration(b) / ipoptPerIteration(a):.1f}×, callbacks per iteration "
                 f"{b['callback_ms_per_iteration'] / a['callback_ms_per_iteration']:.1f}× for 8× the intervals | |")
    if 800 in solve:
        m = solve[800]["peak_rss_MB"]
        L.append(f"| peak memory at N = 800 < 200 MB | {m:.0f} MB (process peak) | {'yes' if m < 200 else 'no'} |")
    L.append("")
    try:
        with open(out_path) as f:
            text = f.read()
    except FileNotFoundError:
        text = ""
    # The section replaces its old self; the sections after it (written by hand, such as the
    # solver settings) stay after it.
    cut = text.find("\n" + SECTION)
    after = ""
    if cut >= 0:
        following = text.find("\n## ", cut + 1)
        after = text[following:].lstrip("\n") if following >= 0 else ""
        text = text[:cut]
    text = text.rstrip("\n") + "\n"
    with open(out_path, "w") as f:
        f.write(text + "\n".join(L) + "\n" + ("\n" + after if after else ""))


if __name__ == "__main__":
    main()
