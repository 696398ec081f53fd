"""Every function of the module against the command line's --json for the same input: the
documents must be equal (the same numbers, to the last bit), and the arrays must be the
documents' (or the CSV files') numbers with the documented shapes and dtypes."""

import json
import os

import numpy as np
import pytest

import sjacert
from conftest import cli_json, doc, run_cli, unstamped


def test_presets_and_scenario_arrays(bantam):
    assert "bantam" in sjacert.presets()
    s = bantam
    assert (s.n, s.m) == (3, 6)
    for name, shape in (("A", (3, 3)), ("B", (3, 6)), ("B_hat", (3, 6)), ("theta1_hat", (6,)),
                        ("theta2_hat", (6,)), ("k_s", (3,)), ("beta", (3,)), ("x0", (3,))):
        a = getattr(s, name)
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == shape, name
    assert s.theta_hat.shape == (2, 6)
    # The resolved TOML of show-config is the scenario's to_toml.
    assert run_cli("show-config", "--preset", "bantam")[1] == s.to_toml()
    # The arrays are those of the resolved configuration, read back by the program.
    doc = cli_json("analyze", "--preset", "bantam")
    assert np.array_equal(np.array(doc["theta_star"]["theta1"]), s.theta1_hat)


def test_from_toml_layers_like_config(tmp_path):
    layer = tmp_path / "gains.toml"
    layer.write_text("[gains]\ngamma = 0.5\nk_s = [0.2, 0.3, 2.0]\n")
    s = sjacert.Scenario.from_toml(layer, preset="bantam")
    assert s.gamma == 0.5 and np.array_equal(s.k_s, [0.2, 0.3, 2.0])
    assert s.to_toml() == run_cli("show-config", "--preset", "bantam", "--config", layer)[1]
    full = tmp_path / "full.toml"
    sjacert.Scenario.preset("bantam").save(full)
    layered = sjacert.Scenario.from_toml(full, layer)
    assert layered.to_toml() == run_cli("show-config", "--config", full, "--config", layer)[1]


def test_from_dict_and_arrays_equal_toml(tmp_path, bantam):
    d = sjacert.Scenario.from_dict({"gains": {"gamma": 0.5}, "uncertainty": {"theta1_deviation": 0.2}}, base="bantam")
    assert d.gamma == 0.5 and np.all(d.box["theta1_minus"] == 0.2) and np.all(d.box["theta2_plus"] == 0.357)
    B_hat = bantam.B * 1.1
    s = sjacert.Scenario(A=bantam.A, B=bantam.B, B_hat=B_hat, theta_hat=(bantam.theta1_hat, bantam.theta2_hat),
                         box=0.25, gains={"k_s": bantam.k_s * 2, "beta": bantam.beta, "gamma": 0.4})
    assert np.array_equal(s.B_hat, B_hat) and np.array_equal(s.k_s, bantam.k_s * 2) and s.gamma == 0.4
    assert np.all(s.box["theta2_minus"] == 0.25)
    # The program given the same configuration as a file computes the same certificate.
    path = tmp_path / "arrays.toml"
    s.save(path)
    from_file = sjacert.Scenario.from_toml(path)
    assert doc(sjacert.analyze(from_file)) == cli_json("analyze", "--config", path)
    assert sjacert.analyze(s).to_dict()["K"] == cli_json("analyze", "--config", path)["K"]


def test_simulate_recorded_equals_cli_and_csv(tmp_path, bantam):
    r = sjacert.simulate(bantam)
    out = tmp_path / "sim"
    assert doc(r) == cli_json("simulate", "--preset", "bantam", "--out", out)
    K = r.t.size
    assert r.t.dtype == np.float64 and r.t.shape == (K,) and K > 100
    for name, cols in (("x", 3), ("state", 3), ("xm", 3), ("e", 3), ("f", 3), ("u_d", 6), ("u", 6), ("v", 6)):
        a = getattr(r, name)
        assert a.shape == (K, cols) and a.dtype == np.float64, name
    assert r.clipped.shape == (K, 6) and r.clipped.dtype == np.bool_
    table = np.loadtxt(out / "simulation.csv", delimiter=",", skiprows=1)
    assert np.array_equal(table[:, 0], r.t)
    assert np.array_equal(table[:, 1:4], r.x)
    assert np.array_equal(table[:, 7:10], r.e)
    assert np.array_equal(table[:, -6:].astype(bool), r.clipped)
    # e = x - xm, sample by sample.
    assert np.array_equal(r.e, r.x - r.xm)
    assert r.guarantee


def test_simulate_summary_and_replay_equal_cli(bantam):
    assert doc(sjacert.simulate(bantam, record=False)) == cli_json("simulate", "--preset", "bantam")
    replay = sjacert.simulate(bantam, record=False, case=3, seed=7, deviation=0.2)
    assert doc(replay) == cli_json("simulate", "--preset", "bantam", "--case", 3, "--seed", 7, "--deviation", 0.2)
    assert replay.t.size == 0


def test_monte_carlo_equals_cli(bantam):
    mc = sjacert.monte_carlo(bantam, cases=6, seed=3, threads=2)
    document = cli_json("montecarlo", "--preset", "bantam", "--cases", 6, "--seed", 3, "--threads", 2)
    assert doc(mc) == document
    assert mc.converged == document["converged"] and mc.total == 6
    cases = mc.cases
    assert cases["theta1"].shape == (6, 6) and cases["theta1"].dtype == np.float64
    assert cases["converged"].dtype == np.bool_ and cases["converged"].sum() == mc.converged
    assert np.array_equal(cases["index"], np.arange(6))
    assert np.array_equal(cases["tail_max_error"], [c["tail_max_error"] for c in document["cases"]])
    fp = mc.failure_probability
    assert fp.upper_bound == document["failure_probability"]["upper_bound"] and 0 < fp.upper_bound < 1
    assert "cases" not in mc.summary and mc.summary.total == 6
    assert mc.guarantee == document["guarantee"]
    # A case replayed alone gives that case's numbers (the per-case streams).
    k = sjacert.simulate(bantam, record=False, case=4, seed=3)
    assert k.summary.tail_max_error == cases["tail_max_error"][4]
    # No number depends on the thread count.
    one = doc(sjacert.monte_carlo(bantam, cases=6, seed=3, threads=1))
    assert {k: v for k, v in one.items() if k != "threads"} == {k: v for k, v in document.items() if k != "threads"}


def test_monte_carlo_data_frame(bantam):
    pd = pytest.importorskip("pandas")
    mc = sjacert.monte_carlo(bantam, cases=3, seed=1, threads=1)
    frame = mc.cases_frame()
    assert isinstance(frame, pd.DataFrame) and len(frame) == 3 and "theta1_6" in frame


def test_monte_carlo_progress_and_out(tmp_path, bantam):
    seen = []
    sjacert.monte_carlo(bantam, cases=4, seed=1, threads=1, progress=lambda d, t: seen.append((d, t)),
                        out=tmp_path / "mc")
    assert seen and seen[-1] == (4, 4)
    assert (tmp_path / "mc" / "montecarlo_cases.csv").is_file()
    with pytest.raises(sjacert.BadInput, match="non-empty"):
        sjacert.monte_carlo(bantam, cases=4, out=tmp_path / "mc")


def test_analyze_equals_cli(bantam):
    a = sjacert.analyze(bantam)
    assert doc(a) == cli_json("analyze", "--preset", "bantam")
    assert isinstance(a.certified, bool)
    assert a.K.shape == (6, 3) and a.Omega.shape == (3, 6)
    d = [0.1, -0.1, 0.05, 0.0, 0.2, -0.2]
    assert doc(sjacert.analyze(bantam, deviation=d)) == cli_json(
        "analyze", "--preset", "bantam", "--deviation", ",".join(map(str, d)))
    assert a.guarantee


def test_certify_equals_cli(bantam):
    c = sjacert.certify(bantam, tolerance=1e-2)
    document = cli_json("certify", "--preset", "bantam", "--tolerance", 0.01)
    assert doc(c) == document
    assert c.p_star == document["p_star"] and isinstance(c.certified, bool)


def test_envelope_equals_cli(bantam):
    e = sjacert.envelope(bantam, steps=2, samples=200, max_deviation=0.3)
    assert doc(e) == cli_json("envelope", "--preset", "bantam", "--steps", 2, "--samples", 200,
                                   "--max-deviation", 0.3)


def test_design_equals_cli(bantam):
    d = sjacert.design(bantam, allocation=False, validate=False)
    assert doc(d) == cli_json("design", "--preset", "bantam", "--orderings", "--no-validate")
    assert isinstance(d.scenario, sjacert.Scenario)


def test_region_equals_cli(bantam):
    r = sjacert.region(bantam, ks_scale=(1, 100, 2), basin=False)
    assert doc(r) == cli_json("region", "--preset", "bantam", "--ks-scale", "1:100:2", "--no-basin")


def test_optimize_equals_cli(bantam):
    o = sjacert.optimize(bantam, budget=3, train_cases=2, validate_cases=2, threads=2)
    assert doc(o) == cli_json("optimize", "--preset", "bantam", "--budget", 3, "--train-cases", 2,
                                   "--validate-cases", 2, "--threads", 2)
    assert "[gains]" in o.gains_toml


def test_robustness_equal_cli(bantam):
    r = sjacert.robustness(bantam, cases=2, bisections=3, threads=1)
    assert doc(r) == cli_json("robustness", "--preset", "bantam", "--cases", 2, "--bisections", 3)
    assert 0 < r.max_sample_period < r.sample_period.smallest_failing


def test_margins_equal_cli(bantam):
    r = sjacert.margins(bantam, frequencies=300)
    assert doc(r) == cli_json("margins", "--preset", "bantam", "--frequencies", 300)
    assert r.guarantee.startswith("numerical") and r.points[0].name == "theta_hat"


def test_falsify_equals_cli(bantam):
    f = sjacert.falsify(bantam, "peak_u", budget=6)
    mine, theirs = doc(f), cli_json("falsify", "--preset", "bantam", "--measure", "peak_u", "--budget", 6)
    # The replay commands differ (a file for the command line, this scenario's to_toml() here).
    for d in (mine, theirs):
        d["worst"].pop("replay")
    assert mine == theirs
    assert f.worst.value >= f.nominal_value
    assert "[sja]" in f.worst.toml and f.guarantee.startswith("optimized")


def test_identify_bench_file_and_arrays_equal_cli(tmp_path, bantam):
    csv = tmp_path / "bench.csv"
    run_cli("bench-data", "--preset", "bantam", "--points", 40, "--out", csv, codes=(0,))
    r = sjacert.identify(bantam, bench=csv, box=True)
    assert {k: v for k, v in doc(r).items() if k != "box"} == cli_json("identify", "--preset", "bantam", "--bench", csv)
    assert r.box_toml is None or "[uncertainty]" in r.box_toml
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    from_arrays = sjacert.identify(bantam, bench=(table[:, 0], table[:, 1], table[:, 2], table[:, 3]))
    plain = sjacert.identify(bantam, bench=csv)
    assert json.dumps(from_arrays.to_dict()["arrays"]) == json.dumps(plain.to_dict()["arrays"])


def test_identify_flight_from_simulation(bantam):
    sim = sjacert.simulate(bantam)
    r = sjacert.identify(bantam, flight=(sim.t, sim.x, sim.v), theta2="hold")
    assert r.guarantee


def test_review_quick_writes_the_report(tmp_path, bantam):
    # The slowest stages are skipped to keep the suite short (as --skip).
    skip = ["optimization", "region", "design"]
    r = sjacert.review(bantam, out=tmp_path / "review", quick=True, skip=skip)
    assert (tmp_path / "review" / "report.html").is_file()
    written = json.loads((tmp_path / "review" / "certificate.json").read_text())
    assert written == r.to_dict()
    document = cli_json("review", "--preset", "bantam", "--quick", "--skip", ",".join(skip))
    # Equal but for the provenance (command line, date, timings).
    def stable(d):
        return {k: v for k, v in d.items() if k != "environment"}
    assert stable(r.to_dict()) == stable(document)
    # The program recomputes the certificate written by the module.
    code, out, err = run_cli("review", "--verify", tmp_path / "review" / "certificate.json", codes=(0,))
    assert code == 0


def test_every_result_states_its_guarantee(bantam):
    for r in (sjacert.analyze(bantam), sjacert.certify(bantam, tolerance=1e-2),
              sjacert.region(bantam, ks_scale=(1, 10, 2), basin=False),
              sjacert.monte_carlo(bantam, cases=2, threads=1), sjacert.simulate(bantam, record=False)):
        assert isinstance(r.guarantee, str) and r.guarantee
    g = sjacert.certify(bantam, tolerance=1e-2).guarantees()
    assert g["/p_star_detail/guarantee"].startswith("verified")
