#!/usr/bin/env python3
"""Flight identification on the tool's own logs, through the command line (issue 20, item 1).

For every preset `sjacert presets` lists and record intervals from the finest (the simulation
step: every step recorded) through the default to a coarse one, `simulate` writes a log of the
true theta and `identify --flight ... --theta2 hold --box-out` either exits 0 with status
"identified" and a box that contains the true theta1 of every array, or exits 1, says why and
writes no box.  Every run keeps stderr empty (no solver log) and its JSON messages one printable
line without memory addresses or "nan".

    identify_check.py SJACERT WORKDIR
"""
import json
import os
import re
import subprocess
import sys

EXE, WORKDIR = sys.argv[1], sys.argv[2]
os.makedirs(WORKDIR, exist_ok=True)
failures = []


def fail(message):
    failures.append(message)
    print("FAIL:", message)


def run(*args):
    return subprocess.run([EXE, *args], cwd=WORKDIR, capture_output=True, text=True)


def toml_vector(text, key):
    m = re.search(r"^" + re.escape(key) + r"\s*=\s*\[([^\]]*)\]", text, re.M)
    if not m:
        raise ValueError(f"no {key} in the TOML text")
    return [float(x) for x in m.group(1).split(",")]


def toml_number(text, key):
    m = re.search(r"^" + re.escape(key) + r"\s*=\s*([-+0-9.eE]+)", text, re.M)
    return float(m.group(1))


def check_messages(node, where):
    """Every string of the JSON document: one printable line, no address, no C 'nan'."""
    if isinstance(node, dict):
        for k, v in node.items():
            check_messages(v, f"{where}/{k}")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            check_messages(v, f"{where}/{i}")
    elif isinstance(node, str):
        if re.search(r"0x[0-9a-fA-F]{4,}", node) or re.search(r"(?<![A-Za-z])-?nan(?![A-Za-z])", node):
            fail(f"{where}: address or nan in {node!r}")
        if any(ord(c) < 0x20 for c in node):
            fail(f"{where}: control character in {node!r}")


presets = [line.split()[0] for line in run("presets").stdout.splitlines() if line.strip()]
if not presets:
    fail("no presets listed")
identified = {}
for preset in presets:
    config = run("show-config", "--preset", preset).stdout
    truth = toml_vector(config, "theta1")
    step = toml_number(config, "step")
    for record in (step, toml_number(config, "record_interval"), 0.1):
        tag = f"{preset}_{record:g}"
        cfg = os.path.join(WORKDIR, f"record_{tag}.toml")
        with open(cfg, "w") as f:
            f.write(f"[simulation]\nrecord_interval = {record!r}\n")
        sim = run("simulate", "--preset", preset, "--config", cfg, "--out", f"log_{tag}", "--force")
        if sim.returncode != 0:
            fail(f"{tag}: simulate exited {sim.returncode}: {sim.stderr}")
            continue
        box = os.path.join(WORKDIR, f"box_{tag}.toml")
        if os.path.exists(box):
            os.remove(box)
        r = run("identify", "--preset", preset, "--config", cfg, "--flight", f"log_{tag}/simulation.csv",
                "--theta2", "hold", "--box-out", box, "--json")
        if r.stderr:
            fail(f"{tag}: stderr is not empty ({len(r.stderr.splitlines())} lines): {r.stderr[:200]!r}")
        try:
            doc = json.loads(r.stdout)
        except json.JSONDecodeError as e:
            fail(f"{tag}: stdout is not JSON ({e})")
            continue
        check_messages(doc, tag)
        status = doc["status"]
        print(f"{tag}: exit {r.returncode}, {status}: {doc['message']}")
        if r.returncode == 0:
            identified[tag] = True
            if status != "identified":
                fail(f"{tag}: exit 0 with status {status}")
            with open(box) as f:
                text = f.read()
            hat = toml_vector(text, "theta1_hat")
            minus = toml_vector(text, "theta1_deviation_minus")
            plus = toml_vector(text, "theta1_deviation_plus")
            for j, t in enumerate(truth):
                lo, hi = hat[j] * (1 - minus[j]), hat[j] * (1 + plus[j])
                if not lo <= t <= hi:
                    fail(f"{tag}: the box [{lo}, {hi}] of theta1[{j + 1}] misses the true {t}")
        elif r.returncode == 1:
            if os.path.exists(box):
                fail(f"{tag}: exit 1 but a box was written")
            if not doc["message"]:
                fail(f"{tag}: exit 1 without a reason")
        else:
            fail(f"{tag}: exit {r.returncode}")
    # Not vacuous: the log at the default record interval is identified.
    if not identified.get(f"{preset}_{toml_number(config, 'record_interval'):g}"):
        fail(f"{preset}: the log at the default record interval is not identified")

sys.exit(1 if failures else 0)
