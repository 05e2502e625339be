#!/usr/bin/env python3
"""Bad-input corpus driver (issue 15, must-have 8): every case runs `frlq` on a temporary copy of
the shipped configs, problems and results with one mutation, and asserts

  * the exit status (2 = bad input, unless the case says otherwise),
  * that stderr names the file (the case's `file`) and matches the case's regex (key or line),
  * that no "internal error" is reported,
  * that no pre-existing file changed or disappeared and no file appeared (results, configs and
    problems hashed before and after; only the advisory lock files `.NAME.frlq-lock` may appear),
  * that no staging is left behind (`*.tmp-*`).

The cases are in bad_input_cases.py (a table: name, command line, mutations, expectation).

Usage: bad_input_corpus.py FRLQ_BINARY [--source DIR] [--jobs N] [--only REGEX] [--keep] [-v]
Prints one line per failing case and a closing line "N passed, N failed".
"""
import argparse
import concurrent.futures
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bad_input_cases  # noqa: E402

# Copied from the source tree into each case's folder: what the commands read and the results a
# bad run must leave alone.
TEMPLATE_DIRS = ["configs", "problems", "results"]
LOCK_FILE = re.compile(r"(^|/)\.[^/]*\.frlq-lock$")
STAGING = re.compile(r"\.tmp-")


def tree_state(root):
    """{relative path: sha256 or 'dir'} of everything under root."""
    state = {}
    for directory, dirs, files in os.walk(root):
        for d in dirs:
            path = os.path.join(directory, d)
            state[os.path.relpath(path, root)] = "dir"
        for f in files:
            path = os.path.join(directory, f)
            rel = os.path.relpath(path, root)
            if os.path.islink(path) or not os.path.isfile(path):
                state[rel] = "special"
                continue
            h = hashlib.sha256()
            with open(path, "rb") as stream:
                for block in iter(lambda: stream.read(1 << 20), b""):
                    h.update(block)
            state[rel] = h.hexdigest()
    return state


def make_template(source, destination):
    for name in TEMPLATE_DIRS:
        src = os.path.join(source, name)
        if os.path.isdir(src):
            shutil.copytree(src, os.path.join(destination, name), symlinks=True,
                            ignore=shutil.ignore_patterns("*.frlq-lock", "*.tmp-*"))


def run_case(case, frlq, template, keep, timeout):
    """Returns (case, list of failure reasons, stderr, elapsed seconds, classification)."""
    work = tempfile.mkdtemp(prefix="frlq_bad_input_")
    reasons = []
    stderr = ""
    started = time.monotonic()
    try:
        shutil.copytree(template, work, dirs_exist_ok=True, symlinks=True)
        try:
            case.prepare(work)
        except (ValueError, OSError) as e:  # a shipped file changed under the case's mutation
            reasons.append(f"case set-up failed: {e}")
            return case, reasons, "", time.monotonic() - started, {
                "clear": False, "wrong_exit": False, "results_changed": False}
        before = tree_state(work)
        argv = [frlq] + [a.replace("{work}", work) for a in case.argv]
        try:
            proc = subprocess.run(argv, cwd=work, stdin=subprocess.DEVNULL, capture_output=True,
                                  timeout=timeout)
            rc = proc.returncode
            stderr = proc.stderr.decode("utf-8", "replace")
        except subprocess.TimeoutExpired as e:
            rc = None
            stderr = (e.stderr or b"").decode("utf-8", "replace")
            reasons.append(f"timed out after {timeout} s")
        after = tree_state(work)
        if rc is not None and rc != case.rc:
            reasons.append(f"exit status {rc}, expected {case.rc}")
        if "internal error" in stderr:
            reasons.append("reported an internal error")
        if case.rc == 2:
            if case.file and case.file not in stderr:
                reasons.append(f"message does not name the file '{case.file}'")
            if case.match and not re.search(case.match, stderr, re.S):
                reasons.append(f"message does not match /{case.match}/")
            if len(stderr) > 4000:
                reasons.append(f"message is {len(stderr)} characters long (a value echoed whole?)")
        changed = [p for p in before if p not in after or after[p] != before[p]]
        added = [p for p in after if p not in before and not LOCK_FILE.search(p)]
        staging = [p for p in after if STAGING.search(p)]
        if changed:
            reasons.append("changed or removed: " + ", ".join(sorted(changed)[:5]))
        if added:
            reasons.append("created: " + ", ".join(sorted(added)[:5]))
        if staging:
            reasons.append("left staging: " + ", ".join(sorted(staging)[:5]))
        klass = {
            "clear": rc == case.rc and not reasons,
            "wrong_exit": rc != case.rc,
            "results_changed": bool(changed or added or staging),
        }
        return case, reasons, stderr, time.monotonic() - started, klass
    finally:
        if keep:
            print(f"kept {case.name}: {work}", file=sys.stderr)
        else:
            shutil.rmtree(work, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("frlq")
    parser.add_argument("--source", default=os.path.abspath(
        os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")))
    parser.add_argument("--jobs", type=int, default=max(2, min(4, os.cpu_count() or 2)))
    parser.add_argument("--only", default="")
    parser.add_argument("--keep", action="store_true")
    parser.add_argument("--timeout", type=float, default=30.0)
    parser.add_argument("-v", "--verbose", action="store_true")
    args = parser.parse_args()
    frlq = os.path.abspath(args.frlq)

    cases = bad_input_cases.cases(args.source)
    names = [c.name for c in cases]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        print("duplicate case names: " + ", ".join(duplicates))
        return 2
    if args.only:
        cases = [c for c in cases if re.search(args.only, c.name)]

    template = tempfile.mkdtemp(prefix="frlq_bad_input_template_")
    passed = failed = expected_failures = 0
    counts = {"clear": 0, "wrong_exit": 0, "results_changed": 0}
    try:
        make_template(args.source, template)
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            futures = [pool.submit(run_case, c, frlq, template, args.keep, args.timeout)
                       for c in cases]
            for future in futures:
                case, reasons, stderr, elapsed, klass = future.result()
                for key in counts:
                    counts[key] += bool(klass[key])
                first_line = stderr.strip().splitlines()[-1] if stderr.strip() else "(no message)"
                if reasons and case.xfail:
                    expected_failures += 1
                    print(f"XFAIL {case.name} ({case.xfail}): {'; '.join(reasons)}")
                elif reasons:
                    failed += 1
                    print(f"FAIL  {case.name} [{elapsed:.1f} s]: {'; '.join(reasons)}\n"
                          f"      $ frlq {' '.join(case.argv)}\n      {first_line[:300]}")
                else:
                    passed += 1
                    if case.xfail:
                        print(f"XPASS {case.name} (marked: {case.xfail})")
                    if args.verbose:
                        print(f"ok    {case.name} [{elapsed:.1f} s]: {first_line[:200]}")
    finally:
        shutil.rmtree(template, ignore_errors=True)
    print(f"{len(cases)} cases: {counts['clear']} clear errors, {counts['wrong_exit']} wrong exit "
          f"statuses, {counts['results_changed']} changed a previous result or input"
          + (f", {expected_failures} known failures (xfail)" if expected_failures else ""))
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
