"""Every command's --help ends with two examples and the exit-code table, and every example runs
as written from an empty directory, ending with 0 or the command's negative verdict 1.

usage: help_examples.py SJACERT_EXE WORKDIR
"""
import os
import re
import shutil
import subprocess
import sys

exe, work = sys.argv[1], sys.argv[2]
bindir = os.path.dirname(os.path.abspath(exe))
top = subprocess.run([exe, "help"], capture_output=True, text=True, check=True).stdout
commands = re.findall(r"^\s{2}([a-z][a-z-]+)\s", top, re.M)
if len(commands) < 10:
    sys.exit(f"sjacert help lists too few commands: {commands}")
env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""))
failures = []
for command in commands:
    text = subprocess.run([exe, command, "--help"], capture_output=True, text=True).stdout
    m = re.search(r"Examples:\n  (.+)\n  (.+)\n\nExit codes:\n((?:  .+\n?)+)", text)
    if not m:
        failures.append(f"{command}: --help has no examples and exit-code table")
        continue
    codes = re.findall(r"^  (\d+)", m.group(3), re.M)
    for code in ("0", "2", "3", "4"):
        if code not in codes:
            failures.append(f"{command}: the exit-code table lacks {code}")
    for example in (m.group(1), m.group(2)):
        if not example.startswith("sjacert "):
            failures.append(f"{command}: example does not start with sjacert: {example}")
        d = os.path.join(work, re.sub(r"[^a-z0-9]+", "_", example)[:80])
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        p = subprocess.run(["bash", "-o", "pipefail", "-c", example], cwd=d, env=env, capture_output=True, text=True,
                           timeout=240)
        allowed = (0, 1) if "1" in codes else (0,)
        if p.returncode not in allowed:
            failures.append(f"{command}: `{example}` exited {p.returncode}: {p.stderr.strip()[-300:]}")
if failures:
    sys.exit("\n".join(failures))
print(f"{len(commands)} commands, {2 * len(commands)} examples run")
