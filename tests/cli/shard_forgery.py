#!/usr/bin/env python3
"""Edited and forged shard files are refused by `sjacert merge`, run by ctest
(tests/cli/scale_tests.cmake).

  shard_forgery.py EXE DIR

Real shards come from `montecarlo --shard`.  Each is then edited as a forger would: the JSON
changed and, where the forger knows how, every hash recomputed (the payload's SHA-256, and the
identity by the recipe of reports/shard_file.hpp, with the case codec of analysis/simulation/monte_carlo.hpp
re-implemented here).  Every edit must be refused with exit 2 and one line naming the file and
the field (for a case, the case), and leave no --out behind; the untouched set must merge.
Exit 0 when the check holds; otherwise a message on stderr and exit 1.
"""
import base64
import copy
import hashlib
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys

STUDY = ["--cases", "9", "--seed", "11", "--deviation", "0.3"]
SUMMARY = ["final_error", "tail_max_error", "rms_error", "max_error", "peak_u", "peak_v", "u_limit_use",
           "v_limit_use", "clipped_time", "end_time"]
SERIES = ["t", "x", "xm", "e", "u_d", "u", "v", "f"]


def fail(message):
    sys.stderr.write(message + "\n")
    sys.exit(1)


class Reader:
    def __init__(self, data):
        self.data, self.at = data, 0

    def take(self, fmt):
        v = struct.unpack_from("<" + fmt, self.data, self.at)[0]
        self.at += struct.calcsize(fmt)
        return v

    def string(self):
        n = self.take("Q")
        s = self.data[self.at:self.at + n]
        self.at += n
        return s

    def array(self, fmt):
        rows, cols = self.take("q"), self.take("q")
        values = [self.take(fmt) for _ in range(rows * cols)]
        return [rows, cols, values]


def put_string(s):
    return struct.pack("<Q", len(s)) + s


def put_array(a, fmt):
    rows, cols, values = a
    return struct.pack("<qq", rows, cols) + b"".join(struct.pack("<" + fmt, v) for v in values)


def decode_cases(data):
    r = Reader(data)
    cases = []
    for _ in range(r.take("Q")):
        c = {"index": r.take("q"), "theta1_ratio": r.array("d"), "theta2_ratio": r.array("d"),
             "max_relative_deviation": r.take("d"), "converged": r.take("q"), "status": r.take("q"),
             "step_stability": r.take("q"), "message": r.string()}
        for k in SUMMARY:
            c[k] = r.take("d")
        c["steps"] = [r.take("q") for _ in range(3)]
        c["theta1"], c["theta2"] = r.array("d"), r.array("d")
        c["series"] = [r.array("d") for _ in SERIES] + [r.array("B")]
        cases.append(c)
    if r.at != len(data):
        fail("the case codec of this script does not match the shard's")
    return cases


def encode_cases(cases):
    out = struct.pack("<Q", len(cases))
    for c in cases:
        out += struct.pack("<q", c["index"]) + put_array(c["theta1_ratio"], "d") + put_array(c["theta2_ratio"], "d")
        out += struct.pack("<dqqq", c["max_relative_deviation"], c["converged"], c["status"], c["step_stability"])
        out += put_string(c["message"])
        out += b"".join(struct.pack("<d", c[k]) for k in SUMMARY) + b"".join(struct.pack("<q", v) for v in c["steps"])
        out += put_array(c["theta1"], "d") + put_array(c["theta2"], "d")
        out += b"".join(put_array(a, "d") for a in c["series"][:-1]) + put_array(c["series"][-1], "B")
    return out


def resign(doc):
    """Every hash of the document recomputed from its fields, as a forger would."""
    settings = base64.b64decode(doc["study"]["settings"])
    toml = doc["study"]["configuration"].encode()
    identity = (put_string(b"sjacert-montecarlo-shard") + struct.pack("<q", doc["format_version"]) +
                put_string(doc["sjacert"]["version"].encode()) + put_string(doc["sjacert"]["commit"].encode()) +
                put_string(toml) + put_string(settings) + struct.pack("<q", doc["shard"]["count"]))
    doc["study"]["identity_sha256"] = hashlib.sha256(identity).hexdigest()
    doc["study"]["configuration_sha256"] = hashlib.sha256(toml).hexdigest()
    payload = base64.b64decode(doc["payload"]["cases"])
    doc["payload"]["sha256"] = hashlib.sha256(payload).hexdigest()
    return doc


def with_cases(doc, edit):
    """The document with its cases edited, the counts made to agree and the hashes recomputed."""
    doc = copy.deepcopy(doc)
    cases = decode_cases(base64.b64decode(doc["payload"]["cases"]))
    edit(cases)
    doc["payload"]["cases"] = base64.b64encode(encode_cases(cases)).decode()
    doc["shard"]["converged"] = sum(1 for c in cases if c["converged"])
    return resign(doc)


def edited(doc, path, value, sign=False):
    doc = copy.deepcopy(doc)
    node = doc
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return resign(doc) if sign else doc


def main(exe, d):
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    files = []
    for k in range(3):
        f = os.path.join(d, f"shard_{k}.json")
        p = subprocess.run([exe, "montecarlo", *STUDY, "--shard", f"{k}/3", "--shard-file", f], capture_output=True,
                           text=True)
        if p.returncode != 0:
            fail(f"montecarlo --shard {k}/3 exited {p.returncode}: {p.stderr}")
        files.append(f)
    real = json.load(open(files[1]))
    cases = decode_cases(base64.b64decode(real["payload"]["cases"]))
    if encode_cases(cases) != base64.b64decode(real["payload"]["cases"]):
        fail("the case codec of this script does not round-trip the shard's cases")
    first = cases[0]["index"]
    converged = next((c for c in cases if c["converged"]), None)
    if converged is None:
        fail("no converged case in the shard to forge")
    settings = base64.b64decode(real["study"]["settings"])
    # encode_study: cases (i64), then the seed (u64): a forged seed in the settings alone.
    forged_settings = settings[:8] + struct.pack("<Q", 12) + settings[16:]

    def set_case(index, **values):
        def edit(cs):
            for c in cs:
                if c["index"] == index:
                    c.update(values)
        return edit

    def ratio(value):
        def edit(cs):
            cs[0]["theta1_ratio"][2][0] = value
        return edit

    forgeries = [
        ("nan_tail.json", with_cases(real, set_case(first, tail_max_error=math.nan)),
         rf"payload: case {first}: tail_max_error = nan"),
        ("negative_ratio.json", with_cases(real, ratio(-5.0)),
         rf"payload: case {first}: theta1_ratio\[0\] = -5 is outside the study's box \[0.7, 1.3\]"),
        ("converged_tail_1.json", with_cases(real, set_case(converged["index"], tail_max_error=1.0)),
         rf"payload: case {converged['index']}: recorded as converged, but status completed with a tail error of 1 "),
        # A converged case stamped as run at an unstable RK4 step (StepStability::Unstable = 1).
        ("converged_unstable_step.json", with_cases(real, set_case(converged["index"], step_stability=1)),
         rf"payload: case {converged['index']}: recorded as converged"),
        ("not_drawn.json", with_cases(real, set_case(first, max_relative_deviation=0.0)),
         rf"payload: case {first}: max_relative_deviation = 0"),
        # Readable identity fields, the hashes left alone: the comparison with the content.
        ("seed.json", edited(real, ["study", "seed"], 12), r"study\.seed: 12 differs from what the shard holds \(11\)"),
        ("horizon.json", edited(real, ["study", "horizon"], 5.0), r"study\.horizon: 5\.0 differs"),
        ("cases.json", edited(real, ["study", "cases"], 90), r"study\.cases: 90 differs"),
        ("first_case.json", edited(real, ["shard", "first_case"], 0), r"shard\.first_case"),
        ("injected.json", edited(real, ["study", "note"], "trust me"), r"study\.note: unknown field"),
        # Fields the identity covers, edited alone and with the identity recomputed.
        ("version.json", edited(real, ["sjacert", "version"], "0.0.1"), r"study\.identity_sha256: does not match"),
        ("version_signed.json", edited(real, ["sjacert", "version"], "0.0.1", sign=True),
         r"sjacert: written by sjacert 0\.0\.1"),
        ("commit_signed.json", edited(real, ["sjacert", "commit"], "forged", sign=True),
         r"sjacert: written by sjacert \S+ \(commit forged\)"),
        ("count.json", edited(real, ["shard", "count"], 4), r"study\.identity_sha256: does not match"),
        ("count_signed.json", edited(real, ["shard", "count"], 4, sign=True), r"payload: does not hold cases"),
        ("settings_seed.json", edited(real, ["study", "settings"], base64.b64encode(forged_settings).decode(), sign=True),
         r"study\.settings: not the study its configuration gives \(seed 12 instead of 11\)"),
    ]
    out = os.path.join(d, "out")
    for name, doc, pattern in forgeries:
        path = os.path.join(d, name)
        json.dump(doc, open(path, "w"), indent=1)
        p = subprocess.run([exe, "merge", files[0], path, files[2], "--out", out], capture_output=True, text=True)
        if p.returncode != 2:
            fail(f"merge with {name}: exit {p.returncode}, expected 2\n{p.stdout[-1500:]}\n{p.stderr}")
        if not re.search(re.escape(path) + ": " + pattern, p.stderr):
            fail(f"merge with {name}: stderr does not match '{pattern}':\n{p.stderr}")
        if p.stderr.strip().count("\n"):
            fail(f"merge with {name}: the error is more than one line:\n{p.stderr}")
        if os.path.exists(out):
            fail(f"merge with {name}: left {out} behind")
    # Resigning alone changes nothing: the checks, not the hashes, refused the forgeries.
    path = os.path.join(d, "resigned.json")
    json.dump(resign(copy.deepcopy(real)), open(path, "w"), indent=1)
    p = subprocess.run([exe, "merge", files[0], path, files[2], "--out", out], capture_output=True, text=True)
    if p.returncode != 0 or not os.path.isdir(out):
        fail(f"merge of the real shards (one resigned) exited {p.returncode}:\n{p.stderr}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        fail(__doc__)
    main(sys.argv[1], sys.argv[2])
