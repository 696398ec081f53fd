#!/usr/bin/env python3
"""Golden file of the review's HTML report: report.html of a quick review of the golden scenario,
with every figure reduced to an empty <svg/> (the figures' own tests check them) and what names
the build, the moment, the machine and the checkout replaced by placeholders.  Any other change
of the report shows up as a failing test with a diff.

usage: html_golden.py SJACERT CONFIG GOLDEN WORKDIR
With SJACERT_UPDATE_GOLDEN=1 the golden file is rewritten instead (review the diff)."""
import difflib
import os
import re
import shutil
import subprocess
import sys

exe, config, golden, work = sys.argv[1:5]
out = os.path.join(work, "review_html_golden")
shutil.rmtree(out, ignore_errors=True)
run = subprocess.run([exe, "review", "--config", config, "--quick", "--skip", "identification", "--out", out],
                     capture_output=True, text=True)
if run.returncode not in (0, 1):
    sys.exit(f"review exited {run.returncode}: {run.stderr}")
with open(os.path.join(out, "report.html"), encoding="utf-8") as f:
    html = f.read()
html = re.sub(r"<svg\b.*?</svg>", "<svg/>", html, flags=re.S)
html = html.replace(os.path.dirname(os.path.abspath(config)), "<tests/golden>")
html = html.replace(os.path.abspath(exe), "sjacert").replace(out, "<out>")
html = re.sub(r"commit (<code>)?[0-9a-f]{7,40}(-dirty)?(</code>)?", "commit <commit>", html)
html = re.sub(r"sjacert \d+\.\d+\.\d+", "sjacert <version>", html)
html = re.sub(r"<td>\d+\.\d+\.\d+, commit", "<td><version>, commit", html)
html = re.sub(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", "<date>", html)
html = re.sub(r"<code>[0-9a-f]{64}</code>", "<code><sha256></code>", html)  # names the checkout's path
html = re.sub(r"<tr><th>(compiler|threads, processes|run times)</th>.*?</tr>", r"<tr><th>\1</th><td>-</td></tr>", html)
if os.environ.get("SJACERT_UPDATE_GOLDEN") == "1":
    with open(golden, "w", encoding="utf-8") as f:
        f.write(html)
    print(f"rewrote {golden}")
    sys.exit(0)
with open(golden, encoding="utf-8") as f:
    expected = f.read()
if html != expected:
    actual = os.path.join(work, "review_html.actual")
    with open(actual, "w", encoding="utf-8") as f:
        f.write(html)
    diff = "".join(list(difflib.unified_diff(expected.splitlines(True), html.splitlines(True), golden, actual))[:80])
    sys.exit(f"the report differs from {golden}:\n{diff}\n(if intended: SJACERT_UPDATE_GOLDEN=1 ctest -R golden_review_html)")
