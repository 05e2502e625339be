#!/usr/bin/env python3
"""Committed results name a clean commit (issue 13, item 7).

Every file under results/ that records where it came from must name a git commit that is
- 40 hexadecimal digits (not "unknown", not abbreviated),
- clean (no "+dirty" suffix: scripts/reproduce_results.sh was run from a clean tree),
- a commit of this repository that is an ancestor of (or equal to) HEAD.
Provenance is found in JSON files (any "git_commit" value, at any depth), in the result markers
(.frlq-result, JSON) and in HTML/Markdown/text reports ("git commit" followed by a hash).

Usage: results_provenance_test.py SOURCE_DIR
Exit 0 when every record is right, 1 otherwise (each bad record printed with its file), 77 (CTest
SKIP) when SOURCE_DIR is not a git checkout (a source tarball has no history to check against).
"""
import json
import os
import re
import subprocess
import sys

HEX40 = re.compile(r"^[0-9a-f]{40}$")
# "git commit" then blanks, a colon, quotes or HTML tags, then the hash (or "unknown").
TEXT_COMMIT = re.compile(
    r"git[ _]commit(?:[\s:=\"'`|*]|</?\w+[^>]*>)*([0-9a-f]{7,40}(?:\+dirty)?|unknown)\b", re.I)


def commits_in_json(value):
    if isinstance(value, dict):
        for k, v in value.items():
            if k == "git_commit" and isinstance(v, str):
                yield v
            else:
                yield from commits_in_json(v)
    elif isinstance(value, list):
        for v in value:
            yield from commits_in_json(v)


def main():
    root = os.path.abspath(sys.argv[1])
    git = ["git", "-C", root]
    if subprocess.run(git + ["rev-parse", "--git-dir"], capture_output=True).returncode != 0:
        print(f"{root} is not a git checkout: nothing to check against")
        return 77
    results = os.path.join(root, "results")
    tracked = subprocess.run(git + ["ls-files", "-z", "results"], capture_output=True,
                             check=True).stdout.decode().split("\0")
    tracked = [t for t in tracked if t]
    checked_commits = {}

    def commit_ok(commit):
        if commit not in checked_commits:
            if not HEX40.match(commit):
                checked_commits[commit] = "not a full 40-digit commit hash (a dirty or unknown tree?)"
            elif subprocess.run(git + ["cat-file", "-e", commit + "^{commit}"],
                                capture_output=True).returncode != 0:
                checked_commits[commit] = "not a commit of this repository"
            elif subprocess.run(git + ["merge-base", "--is-ancestor", commit, "HEAD"],
                                capture_output=True).returncode != 0:
                checked_commits[commit] = "not an ancestor of HEAD"
            else:
                checked_commits[commit] = None
        return checked_commits[commit]

    bad = []
    records = 0
    files_with_provenance = 0
    for rel in tracked:
        path = os.path.join(root, rel)
        name = os.path.basename(rel)
        found = []
        try:
            if name.endswith(".json") or name == ".frlq-result":
                with open(path, encoding="utf-8") as f:
                    found = list(commits_in_json(json.load(f)))
            elif name.endswith((".html", ".md", ".txt")):
                with open(path, encoding="utf-8", errors="replace") as f:
                    found = TEXT_COMMIT.findall(f.read())
        except (OSError, ValueError) as e:
            bad.append(f"{rel}: unreadable ({e})")
            continue
        if found:
            files_with_provenance += 1
        for commit in found:
            records += 1
            problem = commit_ok(commit)
            if problem:
                bad.append(f"{rel}: git commit '{commit}': {problem}")
    # Every result folder must carry provenance somewhere: a folder with none is unaccounted for.
    folders = sorted({t.split("/")[1] for t in tracked if t.count("/") >= 2})
    for folder in folders:
        if not any(t.startswith(f"results/{folder}/") and
                   os.path.basename(t) == ".frlq-result" for t in tracked):
            bad.append(f"results/{folder}/: no .frlq-result marker (not written by frlq?)")
    print(f"{len(tracked)} committed files under results/, {files_with_provenance} with provenance, "
          f"{records} commit records, {len(checked_commits)} distinct commits: "
          + ", ".join(c[:12] for c in sorted(checked_commits)))
    for b in bad:
        print("FAIL " + b)
    if not tracked:
        print("FAIL no committed results under results/")
        return 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
