"""The worst case of `falsify` replays: `simulate` with the layer falsify writes gives the measure
falsify reports, to the last bit (a second path: the configuration reader, the command line and
simulate), for every measure; the worst value is no better than the configured scenario's and
every searched parameter lies in its range; a bad measure is bad input.

usage: falsify_replay_check.py SJACERT_EXE SCENARIO WORKDIR
"""
import json
import os
import shutil
import subprocess
import sys

exe, scenario, work = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


def run(*args, codes=(0,)):
    p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=work)
    if p.returncode not in codes:
        sys.exit(f"{' '.join(map(str, args))} exited {p.returncode} (expected {codes}): {p.stderr}")
    return p


def measure(summary, status, name):
    done = status == "completed"
    return {"tail_error": summary["tail_max_error"] if done else float("inf"),
            "tracking_integral": summary["rms_error"] ** 2 * summary["end_time"] if done else float("inf"),
            "peak_u": summary["peak_u"], "peak_v": summary["peak_v"],
            "clipped_time": summary["clipped_time"]}[name]


for name in ("tail_error", "tracking_integral", "peak_u", "peak_v", "clipped_time"):
    out = os.path.join(work, name)
    p = run("falsify", "--config", scenario, "--measure", name, "--budget", 16, "--initial-error", 0.05,
            "--reference-factor", 0.3, "--out", out, "--json", codes=(0, 1))
    f = json.loads(p.stdout)
    with open(os.path.join(out, "falsify.json")) as g:
        written = json.load(g)
    if written["worst"] != f["worst"]:
        sys.exit(f"{name}: falsify.json and --json disagree on the worst case")
    if not f["simulations"] <= 16:
        sys.exit(f"{name}: {f['simulations']} simulations for a budget of 16")
    for v in f["searched"]["parameters"]:
        if not v["lower"] <= v["value"] <= v["upper"]:
            sys.exit(f"{name}: {v['name']} = {v['value']} outside [{v['lower']}, {v['upper']}]")
    if f["worst"]["value"] < f["nominal_value"]:
        sys.exit(f"{name}: the worst case {f['worst']['value']} is better than the configured {f['nominal_value']}")
    if (p.returncode == 1) == f["worst"]["converged"]:
        sys.exit(f"{name}: exit {p.returncode} with worst.converged = {f['worst']['converged']}")
    s = json.loads(run("simulate", "--config", scenario, "--config", os.path.join(out, "falsify_worst.toml"),
                       "--json").stdout)
    again = measure(s["summary"], s["status"], name)
    if again != f["worst"]["value"]:
        sys.exit(f"{name}: the replay gives {again!r}, falsify reported {f['worst']['value']!r}")
    if not os.path.exists(os.path.join(out, "fig4_error_norm.svg")):
        sys.exit(f"{name}: no figure of the worst case")

p = run("falsify", "--config", scenario, "--measure", "worst", codes=(2,))
if "--measure" not in p.stderr or p.stdout:
    sys.exit(f"a bad measure: {p.stderr!r}")
print("falsify replays: ok")
