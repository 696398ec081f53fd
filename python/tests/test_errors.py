"""Bad input raises sjacert.BadInput (a ValueError) with the command line's message; long
calls release the GIL and stop at KeyboardInterrupt."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import sjacert
from conftest import run_cli

BAD_LAYERS = {
    "wrong size": ("[gains]\nk_s = [1.0, 2.0]\n", "gains.k_s"),
    "not finite": ("[gains]\ngamma = nan\n", "gains.gamma"),
    "non-positive": ("[gains]\ngamma = -1.0\n", "gains.gamma"),
    "unknown key": ("[gains]\ngama = 1.0\n", "gama"),
    "wrong type": ("[plant]\nA = \"three\"\n", "plant.A"),
}


@pytest.mark.parametrize("case", sorted(BAD_LAYERS))
def test_bad_configuration_has_the_cli_message(tmp_path, case):
    text, key = BAD_LAYERS[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(sjacert.BadInput) as error:
        sjacert.Scenario.from_toml(path, preset="bantam")
    assert isinstance(error.value, ValueError)
    message = str(error.value)
    assert key in message and str(path) in message
    code, _, err = run_cli("analyze", "--preset", "bantam", "--config", path, codes=(2,))
    assert err.strip() == f"sjacert: {message}"


def test_missing_key_is_named():
    with pytest.raises(sjacert.BadInput, match="plant"):
        sjacert.Scenario.from_dict({"gains": {"gamma": 1.0}})


def test_bad_dict_and_arrays_name_the_key(bantam):
    with pytest.raises(sjacert.BadInput, match="gains.k_s"):
        sjacert.Scenario.from_dict({"gains": {"k_s": [1.0, 2.0]}}, base="bantam")
    with pytest.raises(sjacert.BadInput, match="gains.gamma"):
        sjacert.Scenario.from_dict({"gains": {"gamma": float("nan")}}, base="bantam")
    with pytest.raises(sjacert.BadInput, match="sja.theta1_hat: expected 5 entries, got 6"):
        sjacert.Scenario(B=np.ones((3, 5)))
    with pytest.raises(sjacert.BadInput, match="preset"):
        sjacert.Scenario.preset("no-such-preset")


def test_bad_options_name_the_option(bantam):
    for call, key in ((lambda: sjacert.monte_carlo(bantam, cases=0), "cases"),
                      (lambda: sjacert.monte_carlo(bantam, cases=2, deviation=float("nan")), "deviation"),
                      (lambda: sjacert.monte_carlo(bantam, cases=2, deviation=1.5), "deviation"),
                      (lambda: sjacert.monte_carlo(bantam, cases=2, threads=-1), "threads"),
                      (lambda: sjacert.analyze(bantam, deviation=[0.1] * 5), "deviation"),
                      (lambda: sjacert.analyze(bantam, theta1=[1.0] * 6), "theta"),
                      (lambda: sjacert.certify(bantam, tolerance=0.0), "tolerance"),
                      (lambda: sjacert.region(bantam, axis=4), "axis"),
                      (lambda: sjacert.optimize(bantam, algorithm="nope"), "algorithm"),
                      (lambda: sjacert.identify(bantam), "bench/flight"),
                      (lambda: sjacert.review(bantam, skip=["nope"]), "skip"),
                      (lambda: sjacert.simulate(bantam, seed=3), "seed")):
        with pytest.raises(sjacert.BadInput, match=key):
            call()


def test_a_wrong_python_type_is_a_type_error(bantam):
    # A value of the wrong kind is a TypeError (Python's convention); a value of the right kind
    # outside its range stays BadInput, a ValueError.
    for call, key in ((lambda: sjacert.monte_carlo(bantam, cases=2, threads="2"), "threads"),
                      (lambda: sjacert.monte_carlo(bantam, cases=2, threads=2.0), "threads"),
                      (lambda: sjacert.monte_carlo(bantam, cases=2, seed=1.5), "seed"),
                      (lambda: sjacert.monte_carlo(bantam, cases=2, seed="1"), "seed"),
                      (lambda: sjacert.monte_carlo(bantam, cases=2, deviation="wide"), "deviation"),
                      (lambda: sjacert.analyze(bantam, theta1=["a"] * 6), "theta1"),
                      (lambda: sjacert.envelope(bantam, max_deviation="0.5"), "max_deviation"),
                      (lambda: sjacert.analyze(42), "Scenario")):
        with pytest.raises(TypeError, match=key):
            call()
    with pytest.raises(sjacert.BadInput, match="seed"):
        sjacert.monte_carlo(bantam, cases=2, seed=-1)
    assert not issubclass(sjacert.BadInput, TypeError)


def test_long_call_releases_the_gil(bantam):
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    t = threading.Thread(target=tick)
    t.start()
    try:
        start = time.monotonic()
        sjacert.monte_carlo(bantam, cases=500, seed=1, threads=1)
        end = time.monotonic()
    finally:
        stop.set()
        t.join()
    # With the GIL held by the call, the other thread would not run until it returns.
    assert len([x for x in ticks if start + 0.01 < x < end - 0.01]) >= 3


def test_keyboard_interrupt_stops_a_long_run():
    script = textwrap.dedent("""
        import sys, time, sjacert
        s = sjacert.Scenario.preset("bantam")
        print("started", flush=True)
        try:
            sjacert.monte_carlo(s, cases=2_000_000, threads=1)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(42)
        sys.exit(0)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=os.environ.copy())
    assert p.stdout.readline().strip() == "started"
    time.sleep(0.5)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    assert "interrupted" in out, err
    assert p.returncode == 42, err
    assert time.monotonic() - sent < 5.0
