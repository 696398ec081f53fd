#!/usr/bin/env python3
"""Checks of `sjacert review` output, run by ctest (tests/cli/review_tests.cmake).

  review_check.py keys CERT                  every documented key of certificate.json is present
  review_check.py agree CERT EXE             p*, epsilon and beta_required equal what `certify --json`
                                             and `analyze --json` print for the embedded scenario
  review_check.py html REPORT CERT           report.html is self-contained (no script, no http URL)
                                             and its verdict table carries the certificate's verdicts
  review_check.py tamper CERT EXE POINTER    --verify of a copy with the number at POINTER changed
                                             exits 1 and names POINTER
  review_check.py edit-scenario CERT EXE MODE  --verify of a copy whose embedded scenario was edited
                                             (MODE: text = the TOML only, rehash = TOML and its SHA-256)
                                             exits 1 and names the differing field
  review_check.py dom REPORT CERT CHROMIUM   the report loaded in headless chromium: no console message, the
                                             DOM holds the verdict table with the certificate's statuses and
                                             values and non-empty figures (CHROMIUM 'none': exit 77, skipped)
Exit 0 when the check holds; otherwise a message on stderr and exit 1.
"""
import hashlib
import html
import json
import os
import re
import subprocess
import sys
import tempfile

# certificate.json fields documented in README.md ("review" section).
TOP_LEVEL = ["format", "format_version", "review", "scenario", "summary", "counts", "results", "reproduction",
             "verification"]
NESTED = {
    "review": ["depth", "plan", "skipped"],
    "scenario": ["name", "source", "description", "notes", "toml", "sha256"],
    "counts": ["holds", "fails", "not_covered"],
    "results": ["point", "step_stability", "box", "envelope", "design", "monte_carlo", "region", "optimization",
                "identification"],
    "reproduction": ["sjacert_version", "git_commit", "compiler", "command", "argv", "date", "seeds",
                     "scenario_sha256", "threads", "run_times", "verify_command"],
    "verification": ["exact", "tolerance", "ignored"],
}
VERDICT_KEYS = ["condition", "title", "equation", "status", "guarantee", "guarantee_text", "value_name", "value",
                "value_text", "message"]
# The conditions the verdict table must list (issue 11).
CONDITIONS = ["decomposition", "assumption3", "dominance", "beta_bound", "ks_condition", "box_dominance",
              "monte_carlo"]
GUARANTEES = {"exact", "verified", "optimized", "sampled_in_time", "sampled", "none"}


def fail(message):
    sys.stderr.write(message + "\n")
    sys.exit(1)


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def pointer_get(doc, pointer):
    for part in pointer.strip("/").split("/"):
        doc = doc[int(part)] if isinstance(doc, list) else doc[part]
    return doc


def pointer_set(doc, pointer, value):
    parts = pointer.strip("/").split("/")
    for part in parts[:-1]:
        doc = doc[int(part)] if isinstance(doc, list) else doc[part]
    last = parts[-1]
    if isinstance(doc, list):
        doc[int(last)] = value
    else:
        doc[last] = value


def check_keys(cert_path):
    cert = load(cert_path)
    missing = [k for k in TOP_LEVEL if k not in cert]
    for section, keys in NESTED.items():
        missing += [f"{section}.{k}" for k in keys if k not in cert.get(section, {})]
    if cert.get("format") != "sjacert-review-certificate":
        missing.append("format = sjacert-review-certificate")
    summary = cert.get("summary", [])
    listed = [v.get("condition") for v in summary]
    missing += [f"summary[condition={c}]" for c in CONDITIONS if c not in listed]
    for v in summary:
        missing += [f"summary[{v.get('condition')}].{k}" for k in VERDICT_KEYS if k not in v]
        if v.get("status") not in ("holds", "fails", "not_covered"):
            missing.append(f"summary[{v.get('condition')}].status = {v.get('status')}")
        if v.get("guarantee") not in GUARANTEES:
            missing.append(f"summary[{v.get('condition')}].guarantee = {v.get('guarantee')}")
        if v.get("guarantee") == "sampled" and not re.search(r"\d+ cases, seed \d+", v.get("guarantee_text", "")):
            missing.append(f"summary[{v.get('condition')}].guarantee_text names no count and seed")
    counts = cert.get("counts", {})
    for status in ("holds", "fails", "not_covered"):
        if counts.get(status) != sum(1 for v in summary if v.get("status") == status):
            missing.append(f"counts.{status} disagrees with the summary")
    scenario = cert.get("scenario", {})
    if hashlib.sha256(scenario.get("toml", "").encode()).hexdigest() != scenario.get("sha256"):
        missing.append("scenario.sha256 is not the SHA-256 of scenario.toml")
    if cert.get("reproduction", {}).get("scenario_sha256") != scenario.get("sha256"):
        missing.append("reproduction.scenario_sha256 != scenario.sha256")
    if missing:
        fail("certificate.json lacks or misstates: " + ", ".join(missing))


def run_json(exe, args):
    p = subprocess.run([exe] + args, capture_output=True, text=True)
    if p.returncode not in (0, 1):
        fail(f"{' '.join(args)} exited {p.returncode}: {p.stderr}")
    return json.loads(p.stdout)


def check_agree(cert_path, exe):
    cert = load(cert_path)
    with tempfile.TemporaryDirectory() as tmp:
        toml = os.path.join(tmp, "scenario.toml")
        with open(toml, "w", encoding="utf-8") as f:
            f.write(cert["scenario"]["toml"])
        certify = run_json(exe, ["certify", "--config", toml, "--json"])
        analyze = run_json(exe, ["analyze", "--config", toml, "--json"])
    pairs = [
        ("/results/box/p_star", certify.get("p_star"), "certify p_star"),
        ("/results/box/p_star_beta", certify.get("p_star_beta"), "certify p_star_beta"),
        ("/results/point/dominance/epsilon", analyze["dominance"]["epsilon"], "analyze dominance.epsilon"),
        ("/results/point/beta/required", analyze["beta"]["required"], "analyze beta.required"),
    ]
    # The verdict table shows the same numbers.
    by_condition = {v["condition"]: v for v in cert["summary"]}
    pairs += [
        ("/summary[dominance]/value", analyze["dominance"]["epsilon"], "analyze dominance.epsilon"),
        ("/summary[beta_bound]/value", analyze["beta"]["required"], "analyze beta.required"),
        ("/summary[box_dominance]/value", certify.get("p_star"), "certify p_star"),
    ]
    differing = []
    for pointer, expected, what in pairs:
        if pointer.startswith("/summary["):
            condition = pointer[len("/summary["):pointer.index("]")]
            got = by_condition[condition]["value"]
        else:
            got = pointer_get(cert, pointer)
        if got != expected:
            differing.append(f"{pointer} = {got!r} but {what} = {expected!r}")
    if differing:
        fail("certificate disagrees with certify/analyze: " + "; ".join(differing))


def verdict_rows(html):
    rows = {}
    for m in re.finditer(r"<tr\b[^>]*\bdata-condition=\"([^\"]+)\"[^>]*>", html):
        tag = m.group(0)
        attrs = dict(re.findall(r"\b(data-[a-z]+)=\"([^\"]*)\"", tag))
        rows[m.group(1)] = attrs
    return rows


def compare_rows(rows, cert, where):
    problems = []
    for v in cert["summary"]:
        row = rows.get(v["condition"])
        if row is None:
            problems.append(f"no verdict row for {v['condition']}")
            continue
        if row.get("data-status") != v["status"]:
            problems.append(f"{v['condition']}: status {row.get('data-status')} vs {v['status']}")
        value = row.get("data-value", "")
        if v["value"] is None:
            if value not in ("", "null", "nan"):
                problems.append(f"{v['condition']}: value {value} vs none")
        elif value == "" or float(value) != v["value"]:
            problems.append(f"{v['condition']}: value {value} vs {v['value']!r}")
    if problems:
        fail(f"{where}: verdict table differs from certificate.json: " + "; ".join(problems))


def check_html(report_path, cert_path):
    with open(report_path, encoding="utf-8") as f:
        html = f.read()
    cert = load(cert_path)
    if re.search(r"<script", html, re.IGNORECASE):
        fail("report.html contains <script")
    m = re.search(r"https?:[^\s\"'<>)]*", html, re.IGNORECASE)
    if m:
        fail(f"report.html contains a URL: {m.group(0)}")
    if re.search(r"<link\b|@import|<iframe|<img\b[^>]*src=\"(?!data:)", html, re.IGNORECASE):
        fail("report.html references an external resource")
    if 'id="verdicts"' not in html:
        fail("report.html has no verdict table (id=verdicts)")
    if html.count("<svg") < 5:
        fail(f"report.html inlines {html.count('<svg')} SVG figures, expected the envelope and Monte Carlo figures")
    compare_rows(verdict_rows(html), cert, "report.html")
    # Every section is there; an optional section that was not run says so (not an empty section).
    sections = dict(re.findall(r'<section id="([a-z_]+)">(.*?)</section>', html, re.DOTALL))
    for name in ("summary", "scenario", "point", "box", "envelope", "design", "montecarlo", "region",
                 "optimization", "identification", "reproduction"):
        if name not in sections:
            fail(f"report.html has no section '{name}'")
    for name in ("region", "optimization", "identification"):
        status = cert["results"][name].get("status")
        if status in ("not_run", "not_available") and f'class="absent" data-status="{status}"' not in sections[name]:
            fail(f"section '{name}' ({status}) does not say so")
    # The Monte Carlo section states the counts of the certificate (a failing study included).
    mc = cert["results"]["monte_carlo"]
    counts = f"{mc['converged']} of {mc['total']} cases converged, {mc['diverged']} diverged"
    if counts not in re.sub(r"<[^>]+>", "", sections["montecarlo"]):
        fail(f"the Monte Carlo section does not state '{counts}'")
    if cert["scenario"]["sha256"] not in sections["reproduction"]:
        fail("the reproduction section does not give the scenario's SHA-256")


def run_verify(exe, cert, extra=()):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "certificate.json")
        with open(path, "w", encoding="utf-8") as f:
            json.dump(cert, f, indent=2)
        return subprocess.run([exe, "review", "--verify", path, *extra], capture_output=True, text=True)


def expect_differs(p, field):
    if p.returncode != 1:
        fail(f"--verify exited {p.returncode}, expected 1\nstdout: {p.stdout}\nstderr: {p.stderr}")
    if field not in p.stdout:
        fail(f"--verify does not name {field}:\n{p.stdout}")


def check_tamper(cert_path, exe, pointer):
    cert = load(cert_path)
    value = pointer_get(cert, pointer)
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        fail(f"{pointer} is not a number: {value!r}")
    pointer_set(cert, pointer, value * (1.0 + 1e-3) + 1e-3)
    expect_differs(run_verify(exe, cert), pointer)


def check_edit_scenario(cert_path, exe, mode):
    cert = load(cert_path)
    toml = cert["scenario"]["toml"]
    edited, n = re.subn(r"(?m)^(gamma\s*=\s*)([0-9.eE+-]+)", lambda m: m.group(1) + repr(float(m.group(2)) * 1.5), toml,
                        count=1)
    if n != 1:
        fail("no 'gamma = <number>' line in the embedded scenario")
    cert["scenario"]["toml"] = edited
    if mode == "text":
        expect_differs(run_verify(exe, cert), "/scenario/sha256")
    elif mode == "rehash":
        digest = hashlib.sha256(edited.encode()).hexdigest()
        cert["scenario"]["sha256"] = digest
        cert["reproduction"]["scenario_sha256"] = digest
        # gamma changes the point certification (the beta bound and the verdict values): the
        # full list of differences (--json) names fields of the point certification.
        p = run_verify(exe, cert, ["--json"])
        expect_differs(p, "/results/point/")
        fields = [d["field"] for d in json.loads(p.stdout)["differences"]]
        if not any(f.startswith("/summary/") for f in fields):
            fail("--verify of an edited scenario names no verdict of the summary: " + ", ".join(fields[:20]))
    else:
        fail(f"unknown mode {mode}")


def check_dom(report_path, cert_path, chromium):
    if chromium == "none" or not os.access(chromium, os.X_OK):
        sys.stderr.write("chromium is not installed: skipped\n")
        sys.exit(77)  # ctest SKIP_RETURN_CODE
    cert = load(cert_path)
    p = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--enable-logging=stderr", "--v=0", "--dump-dom",
                        "file://" + os.path.abspath(report_path)], capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        fail(f"chromium exited {p.returncode}: {p.stderr}")
    console = [line for line in p.stderr.splitlines() if "CONSOLE" in line]
    if console:
        fail("console messages while loading the report:\n" + "\n".join(console))
    dom = p.stdout
    if 'id="verdicts"' not in dom:
        fail("the DOM has no verdict table")
    compare_rows(verdict_rows(dom), cert, "chromium DOM")
    svgs = re.findall(r"<svg\b.*?</svg>", dom, re.DOTALL)
    if len(svgs) < 5:
        fail(f"the DOM holds {len(svgs)} SVG figures")
    empty = [i for i, s in enumerate(svgs) if "<text" not in s and "<path" not in s and "<polyline" not in s]
    if empty:
        fail(f"empty SVG figures in the DOM: {empty}")
    check_axis_titles(dom)


# The axis titles each figure of the review must carry (x, y), by file-name prefix: the quantity
# and unit of the paper's figures (Figs. 2-9) and of the envelope figures.
AXIS_TITLES = {
    "figures/envelope_beta": ("deviation p", "β_required"),
    "figures/envelope_epsilon": ("deviation p", "ε = min_i m_i"),
    "figures/envelope_fractions": ("deviation p", "fraction"),
    "figures/fig2_sja_curve": ("v [V^2]", "u [deg]"),
    "figures/fig3_gust": ("t [s]", "gust velocity [m/s]"),
    "figures/fig4_error_norm": ("t [s]", "||e|| [rad/s]"),
    "figures/fig4_error_e": ("t [s]", "[rad/s]"),
    "figures/fig5_u": ("t [s]", "u [deg]"),
    "figures/fig6_u": ("t [s]", "u [deg]"),
    "figures/fig7_v": ("t [s]", "v [V^2]"),
    "figures/fig8_v": ("t [s]", "v [V^2]"),
    "figures/fig9_state_x": ("t [s]", "[rad/s]"),
}


def check_axis_titles(dom):
    """Every figure of the DOM has its expected axis titles as rendered text, and the x title lies
    below the plot while the y title is turned by 90 degrees (a label, not a legend entry)."""
    figures = re.findall(r'<figure\b[^>]*data-file="([^"]+)"[^>]*>(.*?)</figure>', dom, re.DOTALL)
    if len(figures) < 5:
        fail(f"the DOM holds {len(figures)} <figure> elements with a data-file")
    seen = set()
    for name, body in figures:
        texts = [(m.group(1), html.unescape(re.sub(r"<[^>]+>", "", m.group(2))))
                 for m in re.finditer(r"<text\b([^>]*)>(.*?)</text>", body, re.DOTALL)]
        if not texts:
            fail(f"{name}: no text in the figure (axis titles and tick labels missing)")
        numeric = [t for _, t in texts if re.fullmatch(r"\s*[-+−]?[0-9.]+([eE][-+]?[0-9]+)?(\s*[x×·]\s*10\^?[-+0-9]+)?\s*", t)]
        if len(numeric) < 4:
            fail(f"{name}: {len(numeric)} numeric tick labels, expected labelled ticks on both axes")
        expected = [v for k, v in AXIS_TITLES.items() if name.startswith(k)]
        if not expected:
            continue
        x_title, y_title = expected[0]
        seen.add(name)
        xs = [attrs for attrs, t in texts if t.strip() == x_title or (x_title.startswith("[") and t.endswith(x_title))]
        ys = [attrs for attrs, t in texts if (t.strip() == y_title if not y_title.startswith("[") else t.endswith(y_title))
              and t.strip() != x_title]
        if not xs:
            fail(f"{name}: no x-axis title '{x_title}' in {[t for _, t in texts if re.search('[A-Za-z]', t)][:8]}")
        if not ys:
            fail(f"{name}: no y-axis title '{y_title}' in {[t for _, t in texts if re.search('[A-Za-z]', t)][:8]}")
        if not any(rotated(a) for a in ys):
            fail(f"{name}: the y-axis title '{y_title}' is not drawn along the axis (rotated)")
    missing = [k for k in ("figures/envelope_epsilon", "figures/fig4_error_norm", "figures/fig3_gust")
               if not any(n.startswith(k) for n in seen)]
    if missing:
        fail(f"figures missing from the report: {missing}")


def rotated(attrs):
    """A PLplot SVG text whose transform matrix turns it by ±90 degrees: matrix(a b c d e f), a = 0."""
    m = re.search(r"matrix\(\s*([-0-9.e]+)[ ,]+([-0-9.e]+)", attrs)
    return m is not None and abs(float(m.group(1))) < 1e-6 and abs(abs(float(m.group(2))) - 1.0) < 1e-6


def main(argv):
    if len(argv) < 2:
        fail(__doc__)
    command, args = argv[1], argv[2:]
    if command == "keys":
        check_keys(*args)
    elif command == "agree":
        check_agree(*args)
    elif command == "html":
        check_html(*args)
    elif command == "tamper":
        check_tamper(*args)
    elif command == "edit-scenario":
        check_edit_scenario(*args)
    elif command == "dom":
        check_dom(*args)
    else:
        fail(__doc__)


if __name__ == "__main__":
    main(sys.argv)
