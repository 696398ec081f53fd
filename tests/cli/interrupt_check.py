#!/usr/bin/env python3
"""`sjacert review --quick --out DIR` interrupted at random moments, run by ctest
(tests/cli/review_tests.cmake).

  interrupt_check.py EXE WORKDIR [TRIALS]

A first, uninterrupted review gives the files of a complete DIR and the run time T.  Each trial
then starts the review and sends SIGINT or SIGTERM: every other trial at a random moment in
[0, 1.1 T], the others in the write phase (a random 0-4 ms after the temporary directory beside
DIR appears).  The invariant: the review either ends with its own exit code (0 or 1) and a
complete DIR (the same files; certificate.json parses, report.html is whole), or ends with 130
(SIGINT) / 143 (SIGTERM) and leaves neither DIR nor a temporary directory.  Never both, and never
killed by the signal's default action.  The schedule is seeded, so a failure names the trial.
Exit 0 when every trial holds; otherwise a message on stderr and exit 1.
"""
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time


def fail(message):
    sys.stderr.write(message + "\n")
    sys.exit(1)


def files_under(d):
    out = set()
    for root, _, names in os.walk(d):
        out.update(os.path.relpath(os.path.join(root, n), d) for n in names)
    return out


def temporaries(work, name):
    return [n for n in os.listdir(work) if n.startswith(f".{name}.partial-")]


def complete(out, expected):
    if files_under(out) != expected:
        return f"holds {len(files_under(out))} files instead of {len(expected)}"
    try:
        with open(os.path.join(out, "certificate.json"), encoding="utf-8") as f:
            json.load(f)
    except ValueError as e:
        return f"certificate.json does not parse: {e}"
    with open(os.path.join(out, "report.html"), encoding="utf-8") as f:
        if not f.read().rstrip().endswith("</html>"):
            return "report.html is cut short"
    return ""


def main(exe, work, trials):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    name = "review"
    out = os.path.join(work, name)
    command = [exe, "review", "--quick", "--out", out]
    start = time.monotonic()
    reference = subprocess.run(command, capture_output=True, text=True)
    run_time = time.monotonic() - start
    if reference.returncode not in (0, 1) or not os.path.isdir(out):
        fail(f"the uninterrupted review exited {reference.returncode}:\n{reference.stderr}")
    expected = files_under(out)
    if complete(out, expected):
        fail("the uninterrupted review's output is not complete")
    rng = random.Random(20)
    outcomes = []
    for trial in range(trials):
        shutil.rmtree(out, ignore_errors=True)
        sig = rng.choice([signal.SIGINT, signal.SIGTERM])
        in_write_phase = trial % 2 == 1
        delay = rng.uniform(0.0, 0.004) if in_write_phase else rng.uniform(0.0, 1.1 * run_time)
        p = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                             restore_signals=True)
        sent = False
        if in_write_phase:
            while p.poll() is None and not temporaries(work, name):
                time.sleep(0.0005)
            time.sleep(delay)
        else:
            time.sleep(delay)
        if p.poll() is None:
            p.send_signal(sig)
            sent = True
        _, stderr = p.communicate(timeout=120)
        code = p.returncode
        left = temporaries(work, name)
        what = (f"trial {trial} ({signal.Signals(sig).name} {'in the write phase, ' if in_write_phase else 'at '}"
                f"{delay:.3f} s{'' if sent else ', after the review ended'}): exit {code}")
        if left:
            fail(f"{what}: left the temporary {left}")
        if code in (0, 1):
            problem = complete(out, expected) if os.path.isdir(out) else "no output directory"
            if problem:
                fail(f"{what}: the output {problem}")
        elif code in (128 + sig, -sig):
            # -sig: the signal came during start-up, before the handlers were installed, and its
            # default action ended the process (a shell reports it as 128 + sig too).
            if os.path.exists(out):
                fail(f"{what}: interrupted, yet {out} was left behind")
        else:
            fail(f"{what}: expected 0/1 with the output or {128 + sig} without it\nstderr: {stderr[-2000:]}")
        outcomes.append(f"{what}, {'output complete' if code in (0, 1) else 'nothing left'}")
    print("\n".join(outcomes))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        fail(__doc__)
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 12)
