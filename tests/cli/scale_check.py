#!/usr/bin/env python3
"""Checks of running a study in pieces, run by ctest (tests/cli/scale_tests.cmake).

  scale_check.py shards EXE DIR           shards 0/3, 1/3, 2/3 merged give the unsharded run's JSON and
                                          montecarlo_cases.csv; the shards written in any order merge alike
  scale_check.py reject EXE DIR           merge refuses (exit 2, naming the file) two copies of one shard,
                                          a shard of another seed, a set with one missing, an edited shard,
                                          and leaves no --out behind
  scale_check.py mpi EXE DIR MPIEXEC NP   `MPIEXEC -np NP EXE` montecarlo, region, envelope --simulate and
                                          optimize (--json) equal the single-process runs (MPIEXEC 'none':
                                          exit 77, skipped)
Results are compared apart from the fields that describe the execution (threads, processes).
Exit 0 when the check holds; otherwise a message on stderr and exit 1.
"""
import json
import os
import shutil
import subprocess
import sys

EXECUTION_FIELDS = {"threads", "threads_used", "processes", "sjacert"}
STUDY = ["--cases", "23", "--seed", "11", "--deviation", "0.5"]


def fail(message):
    print(message, file=sys.stderr)
    sys.exit(1)


def run(args, code=0, env=None):
    p = subprocess.run(args, capture_output=True, text=True, env=env)
    if p.returncode != code:
        fail(f"{' '.join(args)}: exit {p.returncode}, expected {code}\nstdout: {p.stdout[-2000:]}\nstderr: {p.stderr[-2000:]}")
    return p


def strip(j):
    if isinstance(j, dict):
        return {k: strip(v) for k, v in j.items() if k not in EXECUTION_FIELDS}
    if isinstance(j, list):
        return [strip(v) for v in j]
    return j


def fresh(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


def write_shards(exe, d, study, count):
    files = []
    for k in reversed(range(count)):  # any order
        f = os.path.join(d, f"shard_{k}.json")
        run([exe, "montecarlo", *study, "--shard", f"{k}/{count}", "--shard-file", f])
        files.insert(0, f)
    return files


def shards(exe, d):
    d = fresh(d)
    whole = os.path.join(d, "whole")
    full = strip(json.loads(run([exe, "montecarlo", *STUDY, "--json", "--out", whole]).stdout))
    files = write_shards(exe, d, STUDY, 3)
    merged_dir = os.path.join(d, "merged")
    merged = strip(json.loads(run([exe, "merge", files[2], files[0], files[1], "--json", "--out", merged_dir]).stdout))
    if merged != full:
        diff = [k for k in full if full[k] != merged.get(k)]
        fail(f"merged shards differ from the unsharded run in {diff}")
    if len(full["cases"]) != 23:
        fail(f"the unsharded run has {len(full['cases'])} cases, expected 23")
    for name in ("montecarlo_cases.csv",):
        a = open(os.path.join(whole, name)).read()
        b = open(os.path.join(merged_dir, name)).read()
        if a != b:
            fail(f"{name} of the merge differs from the unsharded run's")
    if strip(json.load(open(os.path.join(merged_dir, "montecarlo.json")))) != strip(
            json.load(open(os.path.join(whole, "montecarlo.json")))):
        fail("montecarlo.json of the merge differs from the unsharded run's")
    # More shards than cases: the empty shards still count.
    small = ["--cases", "2", "--seed", "5"]
    files = write_shards(exe, fresh(os.path.join(d, "small")), small, 4)
    a = strip(json.loads(run([exe, "montecarlo", *small, "--json"]).stdout))
    b = strip(json.loads(run([exe, "merge", *files, "--json"]).stdout))
    if a != b:
        fail("4 shards of a 2-case study do not merge into the 2-case run")


def reject(exe, d):
    d = fresh(d)
    files = write_shards(exe, d, STUDY, 3)
    out = os.path.join(d, "out")
    other = os.path.join(d, "other_seed.json")
    run([exe, "montecarlo", "--cases", "23", "--seed", "12", "--deviation", "0.5", "--shard", "1/3", "--shard-file", other])
    edited = os.path.join(d, "edited.json")
    j = json.load(open(files[1]))
    j["shard"]["index"] = 2
    json.dump(j, open(edited, "w"))
    tampered = os.path.join(d, "tampered.json")
    text = open(files[1]).read()
    at = text.index('"cases": "') + len('"cases": "') + 40
    text = text[:at] + ("A" if text[at] != "A" else "B") + text[at + 1:]
    open(tampered, "w").write(text)
    cases = [
        ([files[0], files[1], files[1], files[2]], "shard_1.json: shard 1/3 is given twice"),
        ([files[0], other, files[2]], "other_seed.json: belongs to another study .*seed 12 instead of 11"),
        ([files[0], files[2]], "missing 1/3"),
        ([files[0], tampered, files[2]], "tampered.json: payload"),
        ([files[0], edited], "edited.json: payload: does not hold cases"),
        ([files[0], os.path.join(d, "absent.json"), files[2]], "absent.json: cannot read"),
    ]
    import re
    for args, pattern in cases:
        p = run([exe, "merge", *args, "--out", out], code=2)
        if not re.search(pattern, p.stderr):
            fail(f"merge {args}: stderr does not match '{pattern}':\n{p.stderr}")
        if p.stderr.strip().count("\n"):
            fail(f"merge {args}: the error is more than one line:\n{p.stderr}")
        if os.path.exists(out):
            fail(f"merge {args}: left {out} behind")
    # A shard file that exists is not overwritten without --force.
    p = run([exe, "montecarlo", *STUDY, "--shard", "0/3", "--shard-file", files[0]], code=2)
    if "exists" not in p.stderr:
        fail(f"an existing shard file was not refused:\n{p.stderr}")


def mpi(exe, d, mpiexec, np):
    if mpiexec == "none":
        print("no MPI launcher: skipped")
        sys.exit(77)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    launch = [mpiexec, "-np", str(np)]
    for args in (["montecarlo", *STUDY, "--json"],
                 ["region", "--ks-scale", "1:100:3", "--directions", "3", "--json"],
                 ["envelope", "--simulate", "--steps", "3", "--cases", "5", "--json"],
                 ["optimize", "--budget", "12", "--train-cases", "5", "--validate-cases", "3", "--json"]):
        code = 1 if args[0] == "region" else 0  # bantam's region is not certified at these scales
        alone = run([exe, *args], code=code)
        spread = run([*launch, exe, *args], code=code, env=env)
        a, b = json.loads(alone.stdout), json.loads(spread.stdout)
        if strip(a) != strip(b):
            fail(f"{args[0]} under {np} ranks differs from the single-process run")
        if args[0] == "montecarlo" and b["processes"] != np:
            fail(f"montecarlo under {np} ranks reports {b['processes']} processes")


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "shards":
        shards(sys.argv[2], sys.argv[3])
    elif what == "reject":
        reject(sys.argv[2], sys.argv[3])
    elif what == "mpi":
        mpi(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]))
    else:
        fail(f"unknown check {what}")
