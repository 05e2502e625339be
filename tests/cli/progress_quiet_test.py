#!/usr/bin/env python3
"""Progress lines and --quiet on every frlq command (issue 13 item 6).

Runs each command twice on small inputs, in two copies of the needed configs/problems/results
("loud" and "quiet", same relative paths): once with stderr to a file (a log, not a terminal)
and once with --quiet. Checks, per command:
  * --quiet: exit status as without it, and nothing at all on stderr;
  * without it: stderr names the command and the expected stage ("frlq identify: fitting ...");
  * the log rate: at most LOG_LINES_BASE + LOG_LINES_PER_S * seconds lines (no flood);
  * stdout and every result file are the same with and without --quiet, except the masked
    volatile parts (the command line, which holds --quiet; UTC timestamps; wall-time figures on
    lines that state a time: see mask_line).
Then one command under a pseudo-terminal: one line redrawn with '\\r', a single final newline.

Usage: progress_quiet_test.py FRLQ SOURCE_DIR
"""
import fcntl
import os
import pty
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import termios
import time

# A log gets every stage line plus at most ~1 update per second (ProgressLineOptions); the base
# covers the stage lines of the longest command here (run: 5 steps plus the final update).
LOG_LINES_BASE = 10
LOG_LINES_PER_S = 2.0

failures = []


def fail(message):
    failures.append(message)
    print("FAIL: " + message)


ISO_TIME = re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?Z?")
NUMBER = re.compile(r"[-+]?\d+(\.\d+)?([eE][-+]?\d+)?")
# Lines that state a wall time (Ceres' timing table, "118 ms", total_time_s, wall_time_s,
# evaluations per second, a batch job's row in report.html, and the progress lines of the batch's
# jobs, which batch keeps in stderr.txt and job.json): their numbers differ between any two runs.
TIMING = re.compile(r"time|Time|elapsed|wall|\bms\b|_ms\b|per_second|/s\b|Preprocessor|"
                    r"Postprocessor|Minimizer|Total|Residual only evaluation|"
                    r"Jacobian & residual evaluation|Line search|Linear solver|"
                    r"<tr><td>\d{4}-|^frlq \w+: |\"message\": \"frlq \w+: ")


# Wall times inside sentences: "evals=60 0.0417 s", "(60 evaluations, 0.078 s)", "jobs ... in
# 0.8 s, local".
TIMES_IN_TEXT = [
    (re.compile(r"(evals=\d+ )[-+\d.eE]+( s)"), r"\1#\2"),
    (re.compile(r"(evaluations, )[-+\d.eE]+( s\))"), r"\1#\2"),
    (re.compile(r"(\) in )[-+\d.eE]+( s, )"), r"\1#\2"),
]
# CSV columns that hold wall times (history.csv elapsed_s, batch summary.csv wall_time_s).
TIME_COLUMN = re.compile(r"elapsed|wall_time")


def mask_line(line):
    line = line.replace(" --quiet", "")
    line = ISO_TIME.sub("<utc>", line)
    for pattern, replacement in TIMES_IN_TEXT:
        line = pattern.sub(replacement, line)
    if TIMING.search(line):
        line = NUMBER.sub("#", line)
    return line


def mask_csv(text):
    rows = text.splitlines()
    if not rows:
        return text
    columns = [i for i, c in enumerate(rows[0].split(",")) if TIME_COLUMN.search(c)]
    if not columns:
        return text
    out = [rows[0]]
    for row in rows[1:]:
        fields = row.split(",")
        for i in columns:
            if i < len(fields):
                fields[i] = "#"
        out.append(",".join(fields))
    return "\n".join(out)


def timing_block_lines(lines):
    """Indices of the lines inside a JSON object whose key states a wall time (result.json
    "stage_wall_time_s": {"optimizer": 1.28, ...}): their keys name stages, not times, so
    mask_line alone would not see them."""
    inside, depth = set(), 0
    for i, line in enumerate(lines):
        if depth > 0:
            inside.add(i)
            depth += line.count("{") - line.count("}")
        elif line.rstrip().endswith("{") and TIMING.search(line):
            depth = 1
    return inside


def same_masked(a, b):
    """(equal, first differing masked line pair)."""
    if a == b:
        return True, None
    la, lb = a.splitlines(), b.splitlines()
    if len(la) != len(lb):
        return False, ("%d lines" % len(la), "%d lines" % len(lb))
    timing = timing_block_lines(la) & timing_block_lines(lb)
    for i, (x, y) in enumerate(zip(la, lb)):
        if i in timing:
            x, y = NUMBER.sub("#", x), NUMBER.sub("#", y)
        if x != y and mask_line(x) != mask_line(y):
            return False, (mask_line(x)[:300], mask_line(y)[:300])
    return True, None


def prepare(tree, source):
    os.makedirs(tree)
    for d in ("configs", "problems"):
        shutil.copytree(os.path.join(source, d), os.path.join(tree, d))
    os.makedirs(os.path.join(tree, "results"))
    for d in ("tune_iibm_frlq", "identify_iibm"):  # read by export and evaluate
        shutil.copytree(os.path.join(source, "results", d), os.path.join(tree, "results", d))
    # Small tuning budgets: the test is about the output, not the design.
    for name in ("tune_two_mass_belt_frlq.yaml", "tune_two_mass_belt_pd.yaml"):
        path = os.path.join(tree, "configs", name)
        with open(path) as f:
            text = f.read()
        text = re.sub(r"max_evaluations: \d+", "max_evaluations: 60", text)
        text = re.sub(r"global_max_evaluations: \d+", "global_max_evaluations: 30", text)
        text = re.sub(r"local_max_evaluations: \d+", "local_max_evaluations: 30", text)
        with open(path, "w") as f:
            f.write(text)
    with open(os.path.join(tree, "batch_identify.yaml"), "w") as f:
        f.write("batch_name: seeds\nkind: identify\noutput_directory: results/batch_seeds\n"
                "sweep:\n  base_config: [configs/identify_two_mass_belt.yaml]\n"
                "  fit.seed: [1, 2]\nsummary_columns:\n  fit_status: /status\n")


# (name, arguments, text the log must hold). In order: later commands read earlier results.
COMMANDS = [
    ("init", ["init", "starter"], None),
    ("model", ["model", "problems/two_mass_belt"], None),
    ("identify", ["identify", "configs/identify_two_mass_belt.yaml"],
     "frlq identify: fitting 4 parameters"),
    ("evaluate", ["evaluate", "configs/paper_table2.yaml", "--designs",
                  "configs/paper_designs.csv", "--output", "results/evaluate_designs"],
     "frlq evaluate: truth: PD baseline"),
    ("tune", ["tune", "configs/tune_two_mass_belt_pd.yaml"], "frlq tune: optimizing"),
    ("run", ["run", "problems/two_mass_belt"], "frlq run: [2/4] tune 1/2"),
    ("excite", ["excite", "configs/excite_iibm_closed_loop.yaml"],
     "frlq excite: excitation design and simulation"),
    ("frf", ["frf", "configs/frf_iibm_closed_loop.yaml"],
     "frlq frf: estimating the frequency response"),
    ("export", ["export", "results/tune_iibm_frlq", "--output", "results/export_tuned"],
     "frlq export: realisation and quantization analysis"),
    ("report", ["report", "results/identify_two_mass_belt", "results/evaluate_designs",
                "--output", "results/report_two"], "frlq report: reading 2 result folder(s)"),
    ("batch", ["batch", "batch_identify.yaml", "--jobs", "1"], "batch: 2/2 done"),
]


def run(frlq, tree, args):
    start = time.monotonic()
    p = subprocess.run([frlq] + args, cwd=tree, stdin=subprocess.DEVNULL,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120)
    return p.returncode, p.stdout.decode(), p.stderr.decode(), time.monotonic() - start


def read_tree(root):
    files = {}
    for base, _, names in os.walk(root):
        for n in names:
            path = os.path.join(base, n)
            if "frlq-lock" in n:  # holds the writer's process id
                continue
            with open(path, "rb") as f:
                files[os.path.relpath(path, root)] = f.read()
    return files


def check_errors_still_print(frlq, tree):
    """--quiet hides progress, not errors: bad input and a failed batch still say why."""
    status, _, err, _ = run(frlq, tree, ["identify", "configs/no_such_config.yaml", "--quiet"])
    if status != 2 or "no_such_config.yaml" not in err:
        fail("identify --quiet on a missing config: exit %d, stderr %r" % (status, err[:300]))
    else:
        print("ok: --quiet: bad input still exits 2 with the message")
    job = os.path.join(tree, "failing_job.sh")
    with open(job, "w") as f:
        f.write("#!/bin/sh\necho 'this job fails on purpose' >&2\nexit 3\n")
    os.chmod(job, 0o755)
    with open(os.path.join(tree, "batch_identify.yaml")) as f:
        text = f.read().replace("results/batch_seeds", "results/batch_failing")
    with open(os.path.join(tree, "batch_failing.yaml"), "w") as f:
        f.write(text)
    status, _, err, _ = run(frlq, tree, ["batch", "batch_failing.yaml", "--jobs", "1", "--quiet",
                                         "--job-executable", job])
    if status != 1 or "fails on purpose" not in err or "\r" in err:
        fail("batch --quiet with failing jobs: exit %d, stderr %r" % (status, err[:400]))
    else:
        print("ok: batch --quiet: a failed batch still reports its failed jobs on stderr")


def check_terminal(frlq, tree):
    """identify under a 60-column pseudo-terminal: redraws with '\\r' cut to 59 columns (a
    wrapped line cannot be redrawn), ends with one newline."""
    columns = 60
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    p = subprocess.Popen([frlq, "identify", "configs/identify_two_mass_belt.yaml"], cwd=tree,
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    out = b""
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        out += data
    os.close(master)
    p.wait(timeout=60)
    text = out.decode().replace("\r\n", "\n")  # the terminal driver turns \n into \r\n
    if p.returncode != 0:
        fail("identify on a terminal: exit %d" % p.returncode)
    if text.count("\r") < 2 or text.count("\n") != 1 or not text.endswith("\n"):
        fail("identify on a terminal: expected '\\r' redraws and one final newline, got %r"
             % text[:400])
    elif max(len(s) for s in text.rstrip("\n").split("\r")) > columns - 1:
        fail("identify on a %d-column terminal: a redraw longer than %d: %r"
             % (columns, columns - 1, text[:400]))
    else:
        print("ok: terminal: %d redraws within %d columns, one newline"
              % (text.count("\r"), columns - 1))


def main():
    frlq, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    work = tempfile.mkdtemp(prefix="frlq_progress_")
    try:
        loud, quiet = os.path.join(work, "loud"), os.path.join(work, "quiet")
        prepare(loud, source)
        prepare(quiet, source)
        for name, args, expected in COMMANDS:
            status, out, err, seconds = run(frlq, loud, args)
            q_status, q_out, q_err, q_seconds = run(frlq, quiet, args + ["--quiet"])
            if status not in (0, 1):  # 1: a small-budget tune may miss the spec; not an error
                fail("%s: exit %d without --quiet: %s" % (name, status, err[-500:]))
                continue
            if q_status != status:
                fail("%s: exit %d with --quiet, %d without" % (name, q_status, status))
            if q_err:
                fail("%s --quiet: stderr not empty: %r" % (name, q_err[:300]))
            if expected and expected not in err:
                fail("%s: stderr lacks %r: %r" % (name, expected, err[:500]))
            lines = err.count("\n")
            limit = LOG_LINES_BASE + LOG_LINES_PER_S * seconds
            if lines > limit:
                fail("%s: %d log lines in %.1f s (limit %.0f)" % (name, lines, seconds, limit))
            equal, where = same_masked(out, q_out)
            if not equal:
                fail("%s: stdout differs with --quiet: %r vs %r" % (name, where[0], where[1]))
            print("ok: %s: exit %d, %.2f s / %.2f s quiet, %d log line(s), quiet stderr empty"
                  % (name, status, seconds, q_seconds, lines))
        a, b = read_tree(loud), read_tree(quiet)
        if sorted(a) != sorted(b):
            fail("result files differ: only loud %s, only quiet %s"
                 % (sorted(set(a) - set(b)), sorted(set(b) - set(a))))
        compared = 0
        for path in sorted(set(a) & set(b)):
            compared += 1
            if a[path] == b[path]:
                continue
            try:
                ta, tb = a[path].decode(), b[path].decode()
                if path.endswith(".csv"):
                    ta, tb = mask_csv(ta), mask_csv(tb)
                equal, where = same_masked(ta, tb)
            except UnicodeDecodeError:
                equal, where = False, ("binary", "binary")
            if not equal:
                fail("%s differs with --quiet: %r vs %r" % (path, where[0], where[1]))
        print("ok: %d files compared (loud vs quiet trees)" % compared)
        check_terminal(frlq, quiet)
        check_errors_still_print(frlq, quiet)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if failures:
        print("%d failure(s)" % len(failures))
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
