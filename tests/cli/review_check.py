#!/usr/bin/env python3
"""Checks of `sjacert review` output, run by ctest (tests/cli/review_tests.cmake).

  review_check.py keys CERT                  every documented key of certificate.json is present
  review_check.py agree CERT EXE             p*, epsilon and beta_required equal what `certify --json`
                                             and `analyze --json` print for the embedded scenario
  review_check.py html REPORT CERT           report.html is self-contained (no script, no http URL)
                                             and its verdict table carries the certificate's verdicts
  review_check.py stages CERT EXE            the region, optimization and robustness blocks equal what `region
                                             --json`, `optimize --json`, `falsify --json` and `margins --json`
                                             print for the embedded scenario with the settings the plan states
                                             (the quick ones as documented), and their verdict rows follow from
                                             those outputs
  review_check.py tamper CERT EXE POINTER... --verify of a copy with the numbers at the POINTERs changed
                                             exits 1 and names every POINTER
  review_check.py edit-scenario CERT EXE MODE  --verify of a copy whose embedded scenario was edited
                                             (MODE: text = the TOML only, rehash = TOML and its SHA-256)
                                             exits 1 and names the differing field
  review_check.py forge CERT EXE             --verify of a copy with an injected field (in the results, in the
                                             reproduction block, a "threads" key, and one in the environment
                                             block), a forged seed and a forged commit exits 1 and names each
  review_check.py environment CERT EXE       --verify of a copy whose environment block is another machine's
                                             (threads, processes, date, compiler, command line, run times)
                                             exits 0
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
TOP_LEVEL = ["format", "format_version", "review", "scenario", "verdict", "summary", "counts", "results", "reproduction",
             "environment", "verification"]
NESTED = {
    "review": ["depth", "plan", "skipped"],
    "scenario": ["name", "source", "description", "notes", "imports", "toml", "sha256"],
    "counts": ["holds", "fails", "not_covered"],
    "verdict": ["status", "certified", "decided", "binding", "line", "changes", "counts"],
    "results": ["point", "step_stability", "box", "envelope", "design", "monte_carlo", "region", "optimization",
                "robustness", "identification"],
    "reproduction": ["sjacert_version", "git_commit", "command", "seeds", "scenario_sha256", "verify_command"],
    "environment": ["command_line", "argv", "compiler", "date", "threads", "processes", "stage_threads",
                    "run_times"],
    "verification": ["exact", "tolerance", "reported"],
}
# Deeper fields documented in README.md, checked where their stage ran.
DEEP = {
    None: ["review.plan.region.scale_min", "review.plan.region.scale_max", "review.plan.region.scale_steps",
           "review.plan.region.directions", "review.plan.region.box_samples", "review.plan.region.seed",
           "review.plan.region.relative_tolerance", "review.plan.region.max_radius",
           "review.plan.region.max_run_steps", "review.plan.region.command", "review.plan.optimization.budget",
           "review.plan.optimization.algorithm", "review.plan.optimization.seed",
           "review.plan.optimization.train_cases", "review.plan.optimization.train_seed",
           "review.plan.optimization.validate_cases", "review.plan.optimization.validate_seed",
           "review.plan.optimization.command", "review.plan.robustness.falsification.measure",
           "review.plan.robustness.falsification.budget", "review.plan.robustness.falsification.seed",
           "review.plan.robustness.falsification.command", "review.plan.robustness.margins.frequencies",
           "review.plan.robustness.margins.command", "review.plan.robustness.sampled_data.cases",
           "review.plan.robustness.sampled_data.bisections", "review.plan.robustness.sampled_data.command",
           "reproduction.seeds.falsification_search",
           "reproduction.seeds.monte_carlo", "reproduction.seeds.envelope",
           "reproduction.seeds.design_validation", "reproduction.seeds.region",
           "reproduction.seeds.optimization_search", "reproduction.seeds.optimization_training",
           "reproduction.seeds.optimization_validation"],
    "region": ["results.region.status", "results.region.points", "results.region.guarantees.certified_radius",
               "results.region.guarantees.box", "results.region.guarantees.basin"],
    "optimization": ["results.optimization.status", "results.optimization.start", "results.optimization.best.guarantee",
                     "results.optimization.training", "results.optimization.validation",
                     "results.optimization.generalization", "results.optimization.certificate",
                     "results.optimization.history"],
    "robustness": ["results.robustness.falsification.worst.value", "results.robustness.falsification.worst.replay",
                   "results.robustness.falsification.worst.toml", "results.robustness.falsification.guarantee",
                   "results.robustness.margins.points", "results.robustness.margins.worst",
                   "results.robustness.margins.guarantee", "results.robustness.sampled_data.max_sample_period",
                   "results.robustness.sampled_data.max_delay", "results.robustness.sampled_data.guarantee"],
}
VERDICT_KEYS = ["condition", "title", "equation", "status", "guarantee", "guarantee_text", "value_name", "value",
                "value_text", "message"]
# The conditions the verdict table must list (issue 11).
CONDITIONS = ["decomposition", "assumption3", "dominance", "beta_bound", "ks_condition", "w_test", "box_dominance",
              "box_beta", "box_ks", "guard_clipping", "monte_carlo", "physical_limits", "step_stability", "sampled_data", "region",
              "optimization", "falsification", "loop_margins", "identification"]
# The quick review's region and optimization settings (README, "review").
QUICK_REGION = ["--ks-scale", "1:1:1", "--directions", "2"]
QUICK_SAMPLED = ["--cases", "4", "--bisections", "4"]
QUICK_OPTIMIZE = ["--budget", "6", "--train-cases", "4", "--validate-cases", "8"]
QUICK_FALSIFY = ["--measure", "tail_error", "--budget", "12"]
QUICK_MARGINS = ["--frequencies", "200"]
# The layer of the worst case found by search that `review --out` writes (its replay names it).
FALSIFY_LAYER = "data/falsify_worst.toml"
GUARANTEES = {"exact", "verified", "optimized", "sampled", "none"}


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
    for stage, paths in DEEP.items():
        if stage and cert.get("results", {}).get(stage, {}).get("status") in ("not_run", "not_available", None):
            continue
        for path in paths:
            node = cert
            for part in path.split("."):
                node = node.get(part) if isinstance(node, dict) else None
            if node is None:
                missing.append(path)
    for stage, where in (("region", "results.region.guarantees.basin"), ("region", "results.region.guarantees.box")):
        text = cert.get("results", {}).get(stage, {}).get("guarantees", {}).get(where.split(".")[-1], "")
        if cert["results"].get(stage, {}).get("status") not in ("not_run", None) and not (
                text.startswith("sampled") and re.search(r"seed \d+", text)):
            missing.append(f"{where} is not labelled sampled with its seed")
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
        # A sampled row names its sample: a count and a seed, or a fixed set of points (no seed).
        if v.get("guarantee") == "sampled" and not re.search(r"\d+ cases, seed \d+|\d+ points, no seed",
                                                               v.get("guarantee_text", "")):
            missing.append(f"summary[{v.get('condition')}].guarantee_text names no count and seed")
    counts = cert.get("counts", {})
    for status in ("holds", "fails", "not_covered"):
        if counts.get(status) != sum(1 for v in summary if v.get("status") == status):
            missing.append(f"counts.{status} disagrees with the summary")
    # The bottom line, recomputed from the table: certified exactly when every certificate row
    # holds with a proof (exact or verified) and the sign of mu1 is the convergent one; the counts
    # per kind of guarantee add up to the table.
    verdict = cert.get("verdict", {})
    rows = {v.get("condition"): v for v in summary}
    proven = all(rows.get(c, {}).get("status") == "holds" and rows.get(c, {}).get("guarantee") in ("exact", "verified")
                 for c in CERTIFICATE_ROWS)
    convergent = 'mu1_sign = "paper"' not in scenario_toml(cert)
    if verdict.get("certified") != (proven and convergent):
        missing.append(f"verdict.certified = {verdict.get('certified')} but the table says {proven and convergent}")
    if verdict.get("status") != ("CERTIFIED" if verdict.get("certified") else "NOT CERTIFIED"):
        missing.append(f"verdict.status = {verdict.get('status')}")
    if not str(verdict.get("line", "")).startswith(str(verdict.get("status"))):
        missing.append("verdict.line does not start with the status")
    kinds = {"proofs": ("exact", "verified"), "sampled": ("sampled",), "optimized": ("optimized",)}
    vc = verdict.get("counts", {})
    for kind, guarantees in kinds.items():
        for status, word in (("holds", "hold"), ("fails", "fail")):
            n = sum(1 for v in summary if v.get("status") == status and v.get("guarantee") in guarantees)
            if vc.get(kind, {}).get(word) != n:
                missing.append(f"verdict.counts.{kind}.{word} = {vc.get(kind, {}).get(word)}, the table has {n}")
    n_open = sum(1 for v in summary if v.get("status") == "not_covered" or v.get("guarantee") == "none")
    if vc.get("not_covered") != n_open:
        missing.append(f"verdict.counts.not_covered = {vc.get('not_covered')}, the table has {n_open}")
    scenario = cert.get("scenario", {})
    if hashlib.sha256(scenario.get("toml", "").encode()).hexdigest() != scenario.get("sha256"):
        missing.append("scenario.sha256 is not the SHA-256 of scenario.toml")
    if cert.get("reproduction", {}).get("scenario_sha256") != scenario.get("sha256"):
        missing.append("reproduction.scenario_sha256 != scenario.sha256")
    if missing:
        fail("certificate.json lacks or misstates: " + ", ".join(missing))


# The rows that make up the certificate (Theorem 1's conditions at theta_hat and over the box).
CERTIFICATE_ROWS = ["decomposition", "dominance", "beta_bound", "ks_condition", "assumption3", "box_dominance",
                    "box_beta", "box_ks"]


def scenario_toml(cert):
    return cert.get("scenario", {}).get("toml", "")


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


def strip_provenance(doc):
    """A command's JSON without what only says where it ran (the version block and thread counts)."""
    if isinstance(doc, dict):
        return {k: strip_provenance(v) for k, v in doc.items() if k not in ("sjacert", "threads")}
    if isinstance(doc, list):
        return [strip_provenance(v) for v in doc]
    return doc


def first_difference(a, b, where=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return f"{where}/{k} only in one"
            d = first_difference(a[k], b[k], f"{where}/{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} vs {len(b)} entries"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{where}/{i}")
            if d:
                return d
        return None
    return None if a == b else f"{where}: {a!r} vs {b!r}"


def check_stages(cert_path, exe):
    cert = load(cert_path)
    plan = cert["review"]["plan"]
    quick = cert["review"]["depth"] == "quick"
    by_condition = {v["condition"]: v for v in cert["summary"]}
    problems = []
    region_args = plan["region"]["command"].split()[2:]
    optimize_args = plan["optimization"]["command"].split()[2:]
    robust = cert["results"]["robustness"].get("status") != "not_run"
    falsify_args = plan["robustness"]["falsification"]["command"].split()[2:]
    margins_args = plan["robustness"]["margins"]["command"].split()[2:]
    sampled_args = plan["robustness"]["sampled_data"]["command"].split()[2:]
    if falsify_args[:2] != ["--measure", "tail_error"]:
        problems.append(f"the falsification measures {falsify_args[:2]}, not the Monte Carlo criterion's tail_error")
    if quick:
        if falsify_args != QUICK_FALSIFY:
            problems.append(f"quick falsify settings {falsify_args}, documented {QUICK_FALSIFY}")
        if sampled_args != QUICK_SAMPLED:
            problems.append(f"quick robustness settings {sampled_args}, documented {QUICK_SAMPLED}")
        if margins_args != QUICK_MARGINS:
            problems.append(f"quick margins settings {margins_args}, documented {QUICK_MARGINS}")
        if region_args != QUICK_REGION:
            problems.append(f"quick region settings {region_args}, documented {QUICK_REGION}")
        if optimize_args[:len(QUICK_OPTIMIZE)] != QUICK_OPTIMIZE:
            problems.append(f"quick optimize settings {optimize_args}, documented {QUICK_OPTIMIZE}")
    with tempfile.TemporaryDirectory() as tmp:
        toml = os.path.join(tmp, "scenario.toml")
        with open(toml, "w", encoding="utf-8") as f:
            f.write(cert["scenario"]["toml"])
        region = run_json(exe, ["region", "--config", toml, *region_args, "--json"])
        optimize = run_json(exe, ["optimize", "--config", toml, *optimize_args, "--json"])
        if robust:
            falsify = run_json(exe, ["falsify", "--config", toml, *falsify_args, "--json"])
            margins = run_json(exe, ["margins", "--config", toml, *margins_args, "--json"])
            sampled = run_json(exe, ["robustness", "--config", toml, *sampled_args, "--json"])
    pairs = [("region", region, cert["results"]["region"]), ("optimization", optimize, cert["results"]["optimization"])]
    if robust:
        block = cert["results"]["robustness"]
        # The replay names the layer where each command writes it: the review's under data/.
        replay = block["falsification"]["worst"]["replay"]
        if f"--config {FALSIFY_LAYER}" not in replay:
            problems.append(f"the review's replay '{replay}' does not layer {FALSIFY_LAYER}")
        review_falsify = json.loads(json.dumps(block["falsification"]))
        review_falsify["worst"]["replay"] = falsify["worst"]["replay"]
        pairs += [("robustness.falsification", falsify, review_falsify),
                  ("robustness.margins", margins, block["margins"]),
                  ("robustness.sampled_data", sampled, block["sampled_data"])]
    for name, own, recorded in pairs:
        d = first_difference(strip_provenance(own), strip_provenance(recorded))
        if d:
            problems.append(f"results.{name} differs from the command's --json at {d}")
    # The region row: a certified set at c = 1 (either test) holds, none fails.
    c1 = region["points"][0]
    if c1["scale"] != 1:
        problems.append(f"the region's first scale is {c1['scale']}, not the configured gains")
    certified = c1["certified_radius"] is not None or c1["certified_radius_W"] is not None
    # With the sign printed in (16) nothing is certified, whatever the sets.
    paper_sign = re.search(r'(?m)^mu1_sign\s*=\s*"paper"', cert["scenario"]["toml"]) is not None
    certified = certified and not paper_sign
    expected = "holds" if certified else "fails"
    if by_condition["region"]["status"] != expected:
        problems.append(f"region row {by_condition['region']['status']}, region --json says {expected}")
    radii = [r for r in (c1["certified_radius"], c1["certified_radius_W"]) if r is not None]
    if by_condition["region"]["value"] != (max(radii) if certified else None):
        problems.append(f"region row value {by_condition['region']['value']} vs radii {radii}")
    # (46) over the box: every sampled box point certified holds, a (46) failure there or at
    # theta_hat fails, anything else is not covered.
    box = c1["box"]["paper"]["status"]
    ks_at_theta_hat = cert["results"]["point"]["ks"]["passed"]
    expected = ("holds" if box == "certified" else "fails" if box == "ks_fails" or not ks_at_theta_hat
                else "not_covered")
    if by_condition["box_ks"]["status"] != expected:
        problems.append(f"box_ks row {by_condition['box_ks']['status']}, expected {expected} (box {box})")
    # The optimization row: its validation verdict.
    expected = "holds" if optimize["status"] in ("improved", "no_improvement") else "fails"
    if by_condition["optimization"]["status"] != expected or \
            by_condition["optimization"]["value"] != optimize["validation"]["best"]["cost"]:
        problems.append(f"optimization row {by_condition['optimization']['status']} "
                        f"{by_condition['optimization']['value']}, optimize --json: {optimize['status']} "
                        f"{optimize['validation']['best']['cost']}")
    if robust:
        # The falsification row: the worst case found converges (the command's own verdict), its value.
        row = by_condition["falsification"]
        expected = "holds" if falsify["worst"]["converged"] else "fails"
        if row["status"] != expected or row["value"] != falsify["worst"]["value"] or row["guarantee"] != "optimized":
            problems.append(f"falsification row {row['status']} {row['value']} {row['guarantee']}, falsify --json: "
                            f"converged {falsify['worst']['converged']}, value {falsify['worst']['value']}")
        # The margins row: stable at every point evaluated; the smallest disk margin as its value.
        row = by_condition["loop_margins"]
        stable = margins["unstable_points"] == 0
        if row["status"] != ("holds" if stable else "fails") or row["guarantee"] != "sampled" or \
                (stable and row["value"] != margins["worst"]["disk_margin"]):
            problems.append(f"loop_margins row {row['status']} {row['value']}, margins --json: "
                            f"{margins['unstable_points']} unstable, disk margin {margins['worst']['disk_margin']}")
        # The sampled-data row: the configured implementation converges on every case; the
        # largest sample period as its value.
        row = by_condition["sampled_data"]
        conf = sampled["configured"]
        if row["status"] != ("holds" if conf["converged"] == conf["cases"] else "fails") or \
                row["guarantee"] != "sampled" or row["value"] != sampled["max_sample_period"]:
            problems.append(f"sampled_data row {row['status']} {row['value']}, robustness --json: "
                            f"{conf['converged']} of {conf['cases']}, {sampled['max_sample_period']}")
    elif any(by_condition[c]["status"] != "not_covered" for c in ("falsification", "loop_margins", "sampled_data")):
        problems.append("the robustness rows are covered although the stage did not run")
    if problems:
        fail("review stages disagree with region/optimize/falsify/margins: " + "; ".join(problems))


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
    ran = {k for k, v in cert["results"].items() if v.get("status") not in ("not_run", "not_available")}
    if {"envelope", "monte_carlo"} <= ran and html.count("<svg") < 5:
        fail(f"report.html inlines {html.count('<svg')} SVG figures, expected the envelope and Monte Carlo figures")
    compare_rows(verdict_rows(html), cert, "report.html")
    # Every section is there; an optional section that was not run says so (not an empty section).
    sections = dict(re.findall(r'<section id="([a-z_]+)">(.*?)</section>', html, re.DOTALL))
    for name in ("summary", "scenario", "point", "box", "envelope", "design", "montecarlo", "region",
                 "optimization", "robustness", "identification", "reproduction"):
        if name not in sections:
            fail(f"report.html has no section '{name}'")
    for name, key in (("envelope", "envelope"), ("design", "design"), ("montecarlo", "monte_carlo"),
                      ("region", "region"), ("optimization", "optimization"), ("robustness", "robustness"),
                      ("identification", "identification")):
        status = cert["results"][key].get("status")
        if status in ("not_run", "not_available") and f'class="absent" data-status="{status}"' not in sections[name]:
            fail(f"section '{name}' ({status}) does not say so")
    # A section that ran repeats its verdict rows and carries its figures.
    by_condition = {v["condition"]: v for v in cert["summary"]}
    for name, conditions, figures in (("region", ["region", "box_ks"], ["figures/region_radius.svg",
                                                                        "figures/region_basin.svg"]),
                                      ("optimization", ["optimization"], ["figures/optimize_convergence.svg",
                                                                          "figures/optimize_validation_cases.svg"]),
                                      ("robustness", ["falsification", "loop_margins"],
                                       ["figures/falsify_worst_error_norm.svg"])):
        if cert["results"][name].get("status") in ("not_run", "not_available"):
            continue
        for c in conditions:
            line = re.search(rf'class="stage-verdict" data-condition="{c}" data-status="([a-z_]+)"', sections[name])
            if not line or line.group(1) != by_condition[c]["status"]:
                fail(f"section '{name}' does not repeat the {c} verdict ({by_condition[c]['status']})")
        for f in figures:
            if f'data-file="{f}"' not in sections[name]:
                fail(f"section '{name}' lacks the figure {f}")
    # The Monte Carlo section states the counts of the certificate (a failing study included).
    mc = cert["results"]["monte_carlo"]
    counts = f"{mc.get('converged')} of {mc.get('total')} cases converged, {mc.get('diverged')} diverged"
    if "monte_carlo" in ran and counts not in re.sub(r"<[^>]+>", "", sections["montecarlo"]):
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


def check_tamper(cert_path, exe, *pointers):
    cert = load(cert_path)
    for pointer in pointers:
        value = pointer_get(cert, pointer)
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            fail(f"{pointer} is not a number: {value!r}")
        pointer_set(cert, pointer, value * (1.0 + 1e-3) + 1e-3)
    p = run_verify(exe, cert)
    for pointer in pointers:
        expect_differs(p, pointer)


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


def check_forge(cert_path, exe):
    cert = load(cert_path)
    forged = {
        "/results/point/injected": "a claim",
        "/results/monte_carlo/threads": 2,
        "/reproduction/note": "injected",
        "/environment/injected": "a claim",
    }
    for pointer, value in forged.items():
        pointer_set(cert, pointer, value)
    cert["reproduction"]["seeds"]["monte_carlo"] += 1
    cert["reproduction"]["git_commit"] = "0000000"
    fields = list(forged) + ["/reproduction/seeds/monte_carlo", "/reproduction/git_commit"]
    p = run_verify(exe, cert, ["--json"])
    named = [d["field"] for d in json.loads(p.stdout)["differences"]] if p.returncode == 1 else []
    for field in fields:
        expect_differs(p, field)
    extra = [f for f in named if f not in fields]
    if extra:
        fail("--verify names fields that were not forged: " + ", ".join(extra))


def check_environment(cert_path, exe):
    cert = load(cert_path)
    env = cert["environment"]
    env.update({"threads": env["threads"] + 61, "processes": 4, "date": "2031-01-01T00:00:00Z",
                "compiler": "another compiler 1.0", "command_line": "mpirun -np 4 sjacert review --threads 64",
                "argv": ["mpirun", "-np", "4", "sjacert", "review", "--threads", "64"]})
    env["stage_threads"] = {k: 64 for k in env["stage_threads"]}
    env["run_times"] = {k: 1000.0 + i for i, k in enumerate(env["run_times"])}
    p = run_verify(exe, cert)
    if p.returncode != 0 or "reproduced" not in p.stdout:
        fail(f"--verify of another machine's environment exited {p.returncode}:\n{p.stdout}\n{p.stderr}")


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
    "figures/region_radius": ("scale c", "radius of ||e(0)|| [rad/s]"),
    "figures/region_basin": ("scale c", "radius along the direction [rad/s]"),
    "figures/optimize_convergence": ("evaluation", "cost (start = about the sum of the weights)"),
    "figures/optimize_validation_cases": ("case rank", "int ||e||^2 dt [(rad/s)^2 s]"),
    "figures/optimize_validation_error": ("t [s]", "||e|| [rad/s]"),
    "figures/falsify_worst_error_norm": ("t [s]", "||e|| [rad/s]"),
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
    missing = [k for k in ("figures/envelope_epsilon", "figures/fig4_error_norm", "figures/fig3_gust",
                           "figures/region_radius", "figures/optimize_convergence")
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
    elif command == "stages":
        check_stages(*args)
    elif command == "tamper":
        check_tamper(*args)
    elif command == "edit-scenario":
        check_edit_scenario(*args)
    elif command == "forge":
        check_forge(*args)
    elif command == "environment":
        check_environment(*args)
    elif command == "dom":
        check_dom(*args)
    else:
        fail(__doc__)


if __name__ == "__main__":
    main(sys.argv)
