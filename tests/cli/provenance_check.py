"""Provenance stays the user's: a preset's note goes with its value only while the value is the
preset's (show-config writes a fingerprint of the value below each note), and a preset's
description and notes are dropped once the model differs.

usage: provenance_check.py SJACERT_EXE WORKDIR
"""
import json
import os
import re
import subprocess
import sys

exe, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)


def run(*args, code=0):
    p = subprocess.run([exe, *args], capture_output=True, text=True, cwd=work)
    if p.returncode != code:
        sys.exit(f"{' '.join(args)} exited {p.returncode} (expected {code}): {p.stderr}")
    return p


def body(text):
    """The configuration without the writer's first line (it names the source)."""
    return "\n".join(l for l in text.splitlines() if not l.startswith("# Fully resolved configuration"))


preset = run("show-config", "--preset", "bantam").stdout
with open(os.path.join(work, "copy.toml"), "w") as f:
    f.write(preset)
# An unchanged copy keeps every note: writing it again gives the same text.
again = run("show-config", "--config", "copy.toml").stdout
if body(again) != body(preset):
    sys.exit("an unchanged copy of the preset does not write back the same configuration")
if run("show-config", "--config", "copy.toml").stderr:
    sys.exit("an unchanged copy warns")

# A changed gain is the user's: the preset's note about k_s goes, the others stay.
changed = re.sub(r"^k_s = .*$", "k_s = [10000.0, 10000.0, 10000.0]", preset, flags=re.M)
with open(os.path.join(work, "gains.toml"), "w") as f:
    f.write(changed)
out = run("show-config", "--config", "gains.toml").stdout
above_ks = out[:out.index("\nk_s = ")].rsplit("\n", 1)[-1]
if "set in gains.toml" not in above_ks:
    sys.exit(f"the changed k_s is not shown as the user's: {above_ks!r}")
if "k_s = diag(0.10" in out:
    sys.exit("the preset's note about k_s survived a changed k_s")
if "Table 1, by row name" not in out:
    sys.exit("the note of an unchanged value (sja) was dropped")

# A layer that sets a key without a note of its own takes the key from the preset's note too.
with open(os.path.join(work, "layer.toml"), "w") as f:
    f.write("[gains]\nk_s = [5.0, 5.0, 5.0]\n")
out = run("show-config", "--preset", "bantam", "--config", "layer.toml").stdout
above_ks = out[:out.index("\nk_s = ")].rsplit("\n", 1)[-1]
if "set in layer.toml" not in above_ks:
    sys.exit(f"a layered k_s keeps the preset's note: {above_ks!r}")

# Another plant: the preset's description and notes no longer describe it.
other = preset.replace("A = [[-61.1273", "A = [[-61.0", 1)
if other == preset:
    sys.exit("the preset's A was not found")
with open(os.path.join(work, "plant.toml"), "w") as f:
    f.write(other)
p = run("show-config", "--config", "plant.toml")
for key in ("scenario.description", "scenario.notes"):
    if key + ": written for another model" not in p.stderr:
        sys.exit(f"no warning for a stale {key}: {p.stderr}")
cert = json.loads(run("review", "--quick", "--skip", "envelope,design,monte_carlo,region,optimization,robustness",
                      "--config", "plant.toml", "--json", code=1).stdout)
notes = cert["scenario"]["notes"]
if any("B(3,3)" in n or "(16) prints" in n for n in notes):
    sys.exit(f"the review repeats the preset's notes for another plant: {notes}")
if "6 SJA arrays" in cert["scenario"]["description"]:
    sys.exit("the review keeps the preset's description for another plant")
print("provenance: notes follow their values")
