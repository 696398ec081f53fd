"""`montecarlo --jsonl` against `montecarlo --json` (a second rendering of the same study): the
first line is the --json document without "cases" plus "case_lines", and each following line is
the matching entry of "cases", in order; --jsonl with --json or --shard is bad input.

usage: jsonl_check.py SJACERT_EXE
"""
import json
import subprocess
import sys

exe = sys.argv[1]


def run(*args, code=0):
    p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
    if p.returncode != code:
        sys.exit(f"{' '.join(map(str, args))} exited {p.returncode} (expected {code}): {p.stderr}")
    return p.stdout


for cases, extra in ((1, []), (9, ["--seed", "4", "--deviation", "0.3"])):
    doc = json.loads(run("montecarlo", "--cases", cases, "--json", *extra))
    lines = run("montecarlo", "--cases", cases, "--jsonl", *extra).splitlines()
    head = json.loads(lines[0])
    if head.pop("case_lines") != cases or len(lines) != cases + 1:
        sys.exit(f"{cases} cases: {len(lines) - 1} case lines")
    expected_cases = doc.pop("cases")
    if head != doc:
        sys.exit(f"the first line differs from --json without cases: {sorted(set(head) ^ set(doc))}")
    for k, line in enumerate(lines[1:]):
        if json.loads(line) != expected_cases[k]:
            sys.exit(f"case line {k} differs from cases[{k}] of --json")
run("montecarlo", "--cases", 2, "--jsonl", "--json", code=2)
run("montecarlo", "--cases", 2, "--jsonl", "--shard", "0/2", "--shard-file", "never.shard", code=2)
print("montecarlo --jsonl: the study and every case as --json gives them")
