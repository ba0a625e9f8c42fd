#!/usr/bin/env python3
"""Seeded-mutation test of the test suite (README, "Test strength"). Standard library only.

Each mutation of scripts/mutations.txt (an exact text replacement in one source file) is applied
on its own to a scratch copy of the sources in build-mutation/source, which is built
incrementally in build-mutation/build (Release, no benchmarks); then the test binaries of the
file's layer run, fastest first, with --gtest_fail_fast and a time limit. A mutation is KILLED
when a test fails (or crashes, or exceeds the time limit), SURVIVED when every binary passes,
BROKEN when its original text does not occur exactly once or the mutant does not compile.
The working tree is never modified; the scratch file is restored after every mutation, also on
Ctrl-C, SIGTERM or an error (try/finally and signal handlers).

Usage: scripts/mutation_test.sh [--mutations FILE] [--only ID,ID] [--list] [--check] [--jobs N]
                                [--gtest-filter FILTER] [--build-timeout S] [--timeout S] [--table FILE]
Exit status: 0 every mutation killed; 1 some survived or are broken; 2 usage or baseline
failure (the unmutated suite must pass); 130 interrupted.
"""

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORK = os.path.join(ROOT, "build-mutation")
SOURCE = os.path.join(WORK, "source")
BUILD = os.path.join(WORK, "build")
MUTATIONS = os.path.join(ROOT, "scripts", "mutations.txt")
# What the build needs (benchmarks are off).
COPIED = ["CMakeLists.txt", "cmake", "lib", "apps", "tests", "gearboxes"]
# Test binaries per layer of lib/atshift/<layer>/, run in this order (fastest first).
LAYER_TESTS = {
    "core": ["core", "numerics", "io", "gearbox", "powertrain", "simulation", "formats", "ocp", "optimization", "maps",
             "reporting", "cli"],
    "numerics": ["numerics", "gearbox", "powertrain", "simulation", "formats", "ocp", "optimization"],
    "io": ["io", "formats", "gearbox", "powertrain", "reporting", "cli"],
    "gearbox": ["gearbox", "formats", "powertrain", "simulation", "optimization"],
    "powertrain": ["powertrain", "formats", "simulation", "optimization"],
    "simulation": ["simulation", "optimization", "cli"],
    "formats": ["formats", "gearbox", "powertrain", "cli"],
    "ocp": ["ocp", "optimization"],
    "optimization": ["optimization", "maps", "cli"],
    "maps": ["maps", "cli"],
    "reporting": ["reporting", "cli"],
    "apps": ["cli"],  # apps/: the command line, tested through the built binary
}

# Every test binary, fastest first (the baseline runs them in this order).
TEST_ORDER = ["core", "numerics", "io", "gearbox", "powertrain", "simulation", "formats", "ocp", "optimization", "maps",
              "reporting", "cli"]


class Mutation:
    def __init__(self, ident, path, description, original, replacement, line):
        self.id, self.path, self.description = ident, path, description
        self.original, self.replacement, self.line = original, replacement, line

    def layer(self):
        if self.path.startswith("apps/"):
            return "apps"
        match = re.match(r"lib/atshift/([^/]+)/", self.path)
        return match.group(1) if match else None


def unescape(text):
    out, i = [], 0
    while i < len(text):
        if text[i] == "\\" and i + 1 < len(text) and text[i + 1] in "nt\\":
            out.append({"n": "\n", "t": "\t", "\\": "\\"}[text[i + 1]])
            i += 2
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def parse_mutations(path):
    mutations, seen = [], set()
    with open(path, encoding="utf-8") as f:
        for number, raw in enumerate(f, 1):
            line = raw.rstrip("\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            fields = [field.strip() for field in line.split(" @@ ")]
            if len(fields) != 5 or not all(fields[:4]):
                raise SystemExit(f"{path}:{number}: expected 'id @@ file @@ description @@ original @@ replacement'")
            ident = fields[0]
            if ident in seen:
                raise SystemExit(f"{path}:{number}: duplicate id {ident}")
            seen.add(ident)
            mutations.append(Mutation(ident, fields[1], fields[2], unescape(fields[3]), unescape(fields[4]), number))
    return mutations


class Interrupted(Exception):
    pass


def on_signal(signum, _frame):
    raise Interrupted(signal.Signals(signum).name)


def kill_group(pid):
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass  # already gone


def run(command, timeout, log=None):
    """Runs command in its own process group; on timeout or interruption kills that group only.
    Returns (exit status or None on timeout, output)."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               errors="replace", start_new_session=True)
    try:
        output, _ = process.communicate(timeout=timeout)
        status = process.returncode
    except subprocess.TimeoutExpired:
        kill_group(process.pid)
        output, _ = process.communicate()
        status = None
    except BaseException:
        kill_group(process.pid)
        process.communicate()
        raise
    if log is not None:
        log.write(f"$ {' '.join(command)}\n{output}\n")
        log.flush()
    return status, output


def sync_sources():
    """Makes SOURCE a copy of the tree's build inputs. Files whose content differs are copied
    with a new modification time (so the incremental build recompiles them); files gone from
    the tree are removed, and the folders they leave empty; identical files are left alone."""
    wanted = set()
    for entry in COPIED:
        top = os.path.join(ROOT, entry)
        paths = []
        if os.path.isfile(top):
            paths = [entry]
        else:
            for directory, _dirs, files in os.walk(top):
                for name in files:
                    paths.append(os.path.relpath(os.path.join(directory, name), ROOT))
        for relative in paths:
            wanted.add(relative)
            src, dst = os.path.join(ROOT, relative), os.path.join(SOURCE, relative)
            with open(src, "rb") as f:
                content = f.read()
            if os.path.isfile(dst):
                with open(dst, "rb") as f:
                    if f.read() == content:
                        continue
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            with open(dst, "wb") as f:
                f.write(content)
            shutil.copymode(src, dst)
    for entry in COPIED:
        top = os.path.join(SOURCE, entry)
        if not os.path.isdir(top):
            continue
        for directory, _dirs, files in os.walk(top):
            for name in files:
                relative = os.path.relpath(os.path.join(directory, name), SOURCE)
                if relative not in wanted:
                    os.remove(os.path.join(SOURCE, relative))
        # Folders emptied by a move go too (the layer check would take one for a layer).
        for directory, dirs, files in os.walk(top, topdown=False):
            if not os.listdir(directory):
                os.rmdir(directory)


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def targets(binaries):
    return ["atshift_test_" + b for b in binaries]


def build(binaries, jobs, timeout, log):
    return run(["cmake", "--build", BUILD, "-j", str(jobs), "--target"] + targets(binaries), timeout, log)


def run_tests(binaries, deadline, log, gtest_filter=None):
    """Runs the binaries in order until one fails. Returns (killed, what)."""
    for binary in binaries:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return True, f"time limit (before atshift_test_{binary})"
        path = os.path.join(BUILD, "tests", "atshift_test_" + binary)
        extra = [f"--gtest_filter={gtest_filter}"] if gtest_filter else []
        status, output = run([path, "--gtest_fail_fast", "--gtest_brief=1"] + extra, remaining, log)
        if status is None:
            return True, f"time limit in atshift_test_{binary}"
        if status != 0:
            failed = re.findall(r"^\[  FAILED  \] ([^\s,]+)", output, re.MULTILINE)
            if failed:
                return True, failed[0]
            if status < 0:
                return True, f"atshift_test_{binary} crashed ({signal.Signals(-status).name})"
            return True, f"atshift_test_{binary} exit {status}"
    return False, ""


def markdown_table(rows):
    lines = ["| id | file | mutation | result |", "|---|---|---|---|"]
    for m, result in rows:
        lines.append(f"| {m.id} | {os.path.basename(m.path)} | {m.description} | {result} |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--mutations", default=MUTATIONS, help="the mutation list (default scripts/mutations.txt)")
    parser.add_argument("--only", help="comma-separated mutation ids")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    parser.add_argument("--check", action="store_true",
                        help="only verify that every original text occurs exactly once (no build)")
    parser.add_argument("--gtest-filter", help="passed to every test binary (e.g. '-SimulationTest.*': which other "
                        "tests kill a mutation)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--build-timeout", type=float, default=1800, help="seconds per build")
    parser.add_argument("--timeout", type=float, default=600, help="seconds of testing per mutation")
    parser.add_argument("--table", default=os.path.join(WORK, "results.md"), help="where to write the table")
    args = parser.parse_args()

    mutations = parse_mutations(args.mutations)
    if args.only:
        wanted = args.only.split(",")
        unknown = [i for i in wanted if i not in {m.id for m in mutations}]
        if unknown:
            print(f"unknown mutation ids: {', '.join(unknown)}", file=sys.stderr)
            return 2
        mutations = [m for m in mutations if m.id in wanted]
    if args.list:
        for m in mutations:
            print(f"{m.id:32} {m.path}: {m.description}")
        return 0

    # Validity against the working tree: the original occurs exactly once, the layer is known.
    broken = {}
    for m in mutations:
        path = os.path.join(ROOT, m.path)
        if not os.path.isfile(path):
            broken[m.id] = "BROKEN: no such file"
        elif m.layer() not in LAYER_TESTS:
            broken[m.id] = "BROKEN: not under lib/atshift/<layer>/"
        else:
            with open(path, encoding="utf-8") as f:
                count = f.read().count(m.original)
            if count != 1:
                broken[m.id] = f"BROKEN: original text occurs {count} times"
    if args.check:
        for m in mutations:
            print(f"{m.id:32} {broken.get(m.id, 'ok')}")
        return 1 if broken else 0

    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, on_signal)
    os.makedirs(WORK, exist_ok=True)
    log_path = os.path.join(WORK, "log.txt")
    rows = []
    started = time.monotonic()
    with open(log_path, "w", encoding="utf-8") as log:
        try:
            sync_sources()
            status, output = run(["cmake", "-S", SOURCE, "-B", BUILD, "-DCMAKE_BUILD_TYPE=Release",
                                  "-DATSHIFT_BUILD_BENCHMARKS=OFF"], args.build_timeout, log)
            if status != 0:
                print(output, file=sys.stderr)
                print("configuring build-mutation/build failed", file=sys.stderr)
                return 2
            # Baseline: the unmutated suite builds and passes, or no result would mean anything.
            layers = sorted({m.layer() for m in mutations if m.id not in broken})
            baseline = sorted({b for layer in layers for b in LAYER_TESTS[layer]},
                              key=TEST_ORDER.index)
            print(f"baseline: building and running {', '.join(targets(baseline))}", flush=True)
            status, output = build(baseline, args.jobs, args.build_timeout, log)
            if status != 0:
                print(output[-4000:], file=sys.stderr)
                print("the unmutated sources do not build", file=sys.stderr)
                return 2
            killed, what = run_tests(baseline, time.monotonic() + 4 * args.timeout, log, args.gtest_filter)
            if killed:
                print(f"the unmutated suite fails ({what}): fix it first (see {log_path})", file=sys.stderr)
                return 2
            for number, m in enumerate(mutations, 1):
                if m.id in broken:
                    rows.append((m, broken[m.id]))
                    print(f"[{number}/{len(mutations)}] {m.id}: {broken[m.id]}", flush=True)
                    continue
                path = os.path.join(SOURCE, m.path)
                with open(path, encoding="utf-8") as f:
                    original = f.read()
                log.write(f"\n===== {m.id}: {m.description}\n")
                t0 = time.monotonic()
                try:
                    write(path, original.replace(m.original, m.replacement, 1))
                    binaries = LAYER_TESTS[m.layer()]
                    status, output = build(binaries, args.jobs, args.build_timeout, log)
                    if status != 0:
                        result = "BROKEN: the mutant does not build" if status is not None else "BROKEN: build time limit"
                    else:
                        killed, what = run_tests(binaries, time.monotonic() + args.timeout, log, args.gtest_filter)
                        result = f"killed by {what}" if killed else "SURVIVED"
                finally:
                    write(path, original)  # a new modification time: the next build recompiles it
                rows.append((m, result))
                print(f"[{number}/{len(mutations)}] {m.id}: {result} ({time.monotonic() - t0:.0f} s)", flush=True)
        except Interrupted as e:
            print(f"\ninterrupted ({e}); the scratch copy is restored, the working tree was never touched",
                  file=sys.stderr)
            return 130

    table = markdown_table(rows)
    with open(args.table, "w", encoding="utf-8") as f:
        f.write(table + "\n")
    print()
    print(table)
    survived = sum(1 for _, r in rows if r == "SURVIVED")
    bad = sum(1 for _, r in rows if r.startswith("BROKEN"))
    print(f"\n{len(rows)} mutations: {len(rows) - survived - bad} killed, {survived} survived, {bad} broken "
          f"({time.monotonic() - started:.0f} s; table in {os.path.relpath(args.table, ROOT)}, log in "
          f"{os.path.relpath(log_path, ROOT)})")
    return 0 if survived == 0 and bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
