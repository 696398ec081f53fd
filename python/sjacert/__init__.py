"""sjacert: certification and design of RISE-type tracking controllers for aircraft flown by
synthetic jet actuator arrays, from Python.

Every command of the ``sjacert`` program is a function here, computed by the same library, with
the same numbers::

    import sjacert
    s = sjacert.Scenario.preset("bantam")
    r = sjacert.simulate(s)            # r.t, r.e, r.x, r.u, r.v, r.clipped: NumPy arrays
    mc = sjacert.monte_carlo(s, cases=20, seed=1)
    print(mc.converged, mc.failure_probability.upper_bound)
    print(sjacert.analyze(s).certified, sjacert.certify(s).p_star.p_star)

Each function returns a result object whose fields are those of the command's ``--json``
document (``.json`` is its text, ``.to_dict()`` the document, ``.guarantee`` the kind of statement
it makes).  Bad input raises :class:`BadInput` (a ``ValueError``) with the command line's message,
which names the file and the key.  Long calls release the GIL, take ``threads=`` (0: every core;
no number depends on it) and ``progress=callable(done, total)``, and stop at Ctrl-C
(KeyboardInterrupt).  The library has no cancellation point: an interrupted computation is
abandoned and finishes on a thread of its own in the background, its result dropped.
"""

import math
import os
import shutil
import tempfile
import uuid
import warnings

import numpy as np

from . import _core
from ._core import BadInput
from ._results import Record, Result, wrap
from ._toml import dumps as _dumps

__all__ = [
    "BadInput", "Scenario", "presets", "simulate", "monte_carlo", "analyze", "certify", "envelope", "design",
    "region", "optimize", "falsify", "margins", "robustness", "identify", "review", "Record", "Result",
]
__version__ = _core.version

#: The preset used when a scenario is built without one.
DEFAULT_PRESET = "bantam"


def presets():
    """The embedded presets: {name: one-line description}."""
    return dict(_core.presets())


class Scenario:
    """A configuration: the scenario (plant, SJA arrays, reference, gust, gains, box) and the
    settings of the runs made on it ([simulation], [montecarlo], ...), validated by the library.

    Build one with :meth:`preset`, :meth:`from_toml`, :meth:`from_dict` or from arrays
    (``Scenario(A=..., B=..., theta1_hat=..., ...)``, see :meth:`from_arrays`).  Properties are
    NumPy arrays; :meth:`to_toml` is the fully resolved configuration, which
    ``sjacert ... --config FILE`` reads back to the same scenario.
    """

    def __init__(self, **arrays):
        """``Scenario()`` is the default preset; with keywords, :meth:`from_arrays`."""
        other = Scenario.from_arrays(**arrays) if arrays else Scenario.preset(DEFAULT_PRESET)
        self._layers = other._layers
        self._configuration = other._configuration

    @classmethod
    def _from_layers(cls, layers):
        self = cls.__new__(cls)
        self._layers = list(layers)
        self._configuration = _core.Configuration(self._layers)
        for w in self._configuration.warnings:
            warnings.warn(w, stacklevel=3)
        return self

    @classmethod
    def preset(cls, name):
        """An embedded preset (see :func:`presets`), as ``--preset NAME``."""
        return cls._from_layers([_core.preset_layer(name)])

    @classmethod
    def from_toml(cls, *paths, preset=None):
        """TOML files layered in order (later keys override earlier ones), on top of ``preset``
        when given: as ``--preset P --config F1 --config F2 ...``."""
        if not paths and preset is None:
            preset = DEFAULT_PRESET
        layers = [_core.preset_layer(preset)] if preset is not None else []
        layers += [_core.file_layer(os.fspath(p)) for p in paths]
        return cls._from_layers(layers)

    @classmethod
    def from_dict(cls, document, base=None, source="<dict>"):
        """A configuration given as nested dictionaries with the TOML file's tables and keys
        (``{"plant": {"A": ...}, "gains": {"k_s": [...]}}``; arrays may be NumPy arrays), on top
        of ``base`` (a preset name or a Scenario) when given, else complete by itself."""
        layers = []
        if isinstance(base, Scenario):
            layers = list(base._layers)
        elif base is not None:
            layers = [_core.preset_layer(base)]
        return cls._from_layers(layers + [(_dumps(document), source)])

    @classmethod
    def from_arrays(cls, A=None, B=None, theta1_hat=None, theta2_hat=None, *, B_hat=None, theta_hat=None, box=None,
                    gains=None, k_s=None, beta=None, gamma=None, base=DEFAULT_PRESET, **tables):
        """A scenario from arrays on top of the preset ``base``: the plant ``A`` (n×n), ``B``
        (n×m) and ``B_hat`` (the allocation's estimate, default B), the SJA estimates
        ``theta1_hat``, ``theta2_hat`` (m each; or ``theta_hat=(theta1_hat, theta2_hat)``), the
        box (``box=p`` for ±p on θ1 and θ2, or ``{"theta1_deviation": ..., "theta2_deviation":
        ...}``) and the gains (``gains={"k_s": ..., "beta": ..., "gamma": ...}`` or the
        keywords).  Other tables go as keywords of the TOML table's name
        (``reference={"A_m": ..., "B_m": ...}``, ``initial={"x0": ...}``).  Whatever is not given
        is the base preset's; sizes must agree (the error names the key)."""
        d = {k: dict(v) for k, v in tables.items()}
        plant = d.setdefault("plant", {})
        for key, value in (("A", A), ("B", B), ("B_hat", B_hat)):
            if value is not None:
                plant[key] = np.asarray(value, dtype=float)
        if theta_hat is not None:
            theta1_hat, theta2_hat = theta_hat
        sja = d.setdefault("sja", {})
        for key, value in (("theta1_hat", theta1_hat), ("theta2_hat", theta2_hat)):
            if value is not None:
                sja[key] = np.asarray(value, dtype=float)
        g = d.setdefault("gains", {})
        g.update(gains or {})
        for key, value in (("k_s", k_s), ("beta", beta), ("gamma", gamma)):
            if value is not None:
                g[key] = value
        if box is not None:
            u = d.setdefault("uncertainty", {})
            if isinstance(box, dict):
                u.update(box)
            else:
                u["theta1_deviation"] = box
                u["theta2_deviation"] = box
        d = {k: v for k, v in d.items() if v}
        return cls.from_dict(d, base=base, source="<arrays>")

    def updated(self, document):
        """This configuration with the keys of ``document`` (as :meth:`from_dict`) on top."""
        return Scenario.from_dict(document, base=self)

    def to_toml(self):
        """The fully resolved configuration as TOML (every default explicit)."""
        return self._configuration.to_toml()

    def save(self, path):
        """Writes :meth:`to_toml` to ``path`` (for ``sjacert ... --config path``)."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.to_toml())

    name = property(lambda self: self._configuration.name, doc="The scenario's name.")
    description = property(lambda self: self._configuration.description)
    source = property(lambda self: self._configuration.source, doc="Its files or preset, as messages name it.")
    n = property(lambda self: self._configuration.n, doc="States.")
    m = property(lambda self: self._configuration.m, doc="SJA arrays.")
    A = property(lambda self: self._configuration.A, doc="Plant matrix A (n×n), eq. (1).")
    B = property(lambda self: self._configuration.B, doc="Input matrix B (n×m), eq. (1).")
    B_hat = property(lambda self: self._configuration.B_hat, doc="Estimate of B used by the allocation (n×m).")
    theta1_hat = property(lambda self: self._configuration.theta1_hat, doc="Estimates of θ1 per array (m).")
    theta2_hat = property(lambda self: self._configuration.theta2_hat, doc="Estimates of θ2 per array (m).")
    theta_hat = property(lambda self: np.vstack([self.theta1_hat, self.theta2_hat]),
                         doc="θ̂ as a 2×m array: rows θ1, θ2.")
    theta1_true = property(lambda self: self._configuration.theta1_true, doc="True θ1 of the simulated plant.")
    theta2_true = property(lambda self: self._configuration.theta2_true, doc="True θ2 of the simulated plant.")
    k_s = property(lambda self: self._configuration.k_s, doc="Gain k_s (n).")
    beta = property(lambda self: self._configuration.beta, doc="Gain β (n).")
    gamma = property(lambda self: self._configuration.gamma, doc="Gain γ.")
    x0 = property(lambda self: self._configuration.x0, doc="Initial plant state.")
    xm0 = property(lambda self: self._configuration.xm0, doc="Initial reference state.")

    @property
    def gains(self):
        """{"k_s": array, "beta": array, "gamma": float}."""
        return {"k_s": self.k_s, "beta": self.beta, "gamma": self.gamma}

    @property
    def box(self):
        """The uncertainty box: relative deviations below / above θ̂ per array, for θ1 and θ2."""
        c = self._configuration
        return {"theta1_minus": c.theta1_deviation_minus, "theta1_plus": c.theta1_deviation_plus,
                "theta2_minus": c.theta2_deviation_minus, "theta2_plus": c.theta2_deviation_plus}

    def __repr__(self):
        return f"<sjacert.Scenario '{self.name}' n={self.n} m={self.m} from {self.source}>"


def _configuration(s):
    if isinstance(s, str):
        s = Scenario.preset(s)
    if not isinstance(s, Scenario):
        raise TypeError("expected a sjacert.Scenario (or a preset name)")
    return s._configuration


def _threads(threads):
    if threads is None:
        return 0
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
        raise TypeError(f"threads: expected an integer, got {type(threads).__name__} {threads!r}")
    return int(threads)


def _seed(name, seed):
    """A seed: an integer in [0, 2^63 - 1] (the range of the configuration's seeds)."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {type(seed).__name__} {seed!r}")
    if not 0 <= int(seed) <= 2**63 - 1:
        raise BadInput(f"{name}: {seed!r} is not an integer in [0, 2^63-1]")
    return int(seed)


def _floats(name, values):
    """A sequence of finite numbers (list), or [] for None."""
    if values is None:
        return []
    try:
        a = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected numbers, got {type(values).__name__} {values!r}") from None
    if a.ndim != 1:
        raise BadInput(f"{name}: expected one number per array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise BadInput(f"{name}: {a.tolist()} holds a number that is not finite")
    return a.tolist()


def _finite(name, value):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__} {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise BadInput(f"{name}: {value!r} is not a finite number")
    return v


def _write_outputs(out, files, force):
    """Writes {path: bytes} into the directory ``out`` all or nothing (as ``--out``): the files go
    into a temporary sibling renamed into place; an existing non-empty directory is refused
    (BadInput) unless ``force``, which replaces it whole."""
    target = os.path.abspath(os.fspath(out))
    if os.path.exists(target) and not os.path.isdir(target):
        raise BadInput(f"out {out}: exists and is not a directory")
    if not force and os.path.isdir(target) and os.listdir(target):
        raise BadInput(f"out {out}: is a non-empty directory; use force=True to replace it")
    parent = os.path.dirname(target)
    os.makedirs(parent, exist_ok=True)
    tmp = os.path.join(parent, f".{os.path.basename(target)}.partial-{uuid.uuid4().hex[:8]}")
    try:
        for name, content in files.items():
            path = os.path.join(tmp, name)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "wb") as f:
                f.write(content if isinstance(content, bytes) else content.encode())
        os.makedirs(tmp, exist_ok=True)
        if os.path.exists(target):
            old = tmp + ".old"
            os.rename(target, old)
            os.rename(tmp, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return target


def _files(pairs):
    return [(name, content.encode() if isinstance(content, str) else content) for name, content in pairs]


# ---- results ---------------------------------------------------------------------------------

class SimulationResult(Result):
    """``sjacert simulate --json``, with the time series (when recorded) as NumPy arrays:
    ``t`` (K), ``x``/``state``, ``xm``, ``e``, ``f`` (K×n), ``u_d``, ``u``, ``v`` (K×m) and
    ``clipped`` (K×m, bool: the guard (6) active)."""

    kind = "one simulation (a sample, not a proof)"

    def __init__(self, text, series):
        super().__init__(text)
        for key, value in series.items():
            value = np.asarray(value)
            object.__setattr__(self, key, value.astype(bool) if key == "clipped" else value)
        object.__setattr__(self, "state", self.x)


class MonteCarloResult(Result):
    """``sjacert montecarlo --json``: ``converged`` (cases), ``total``, ``diverged``,
    ``failure_probability`` (the one-sided Clopper–Pearson bound), ``worst``, ``guarantee``, and
    ``cases``: the per-case table as a dict of NumPy arrays (``theta1`` is cases×m)."""

    @property
    def cases(self):
        rows = self._document["cases"]
        if not rows:
            return {}
        table = {}
        for key in rows[0]:
            column = [r[key] for r in rows]
            if all(isinstance(v, bool) for v in column):
                table[key] = np.array(column, dtype=bool)
            elif all(isinstance(v, str) for v in column):
                table[key] = np.array(column, dtype=object)
            else:
                a = wrap(column)
                table[key] = a if isinstance(a, np.ndarray) else np.array(column, dtype=object)
        return table

    @property
    def summary(self):
        """The document without the per-case table."""
        return Record({k: v for k, v in self._document.items() if k != "cases"})

    @property
    def clopper_pearson(self):
        """The one-sided Clopper–Pearson bound on the failure probability (its JSON object)."""
        return self.failure_probability

    def cases_frame(self):
        """The per-case table as a pandas DataFrame (array columns split per array, theta1_1,
        theta1_2, ...); needs pandas."""
        import pandas as pd  # optional dependency

        columns = {}
        for key, value in self.cases.items():
            if value.ndim == 2:
                for j in range(value.shape[1]):
                    columns[f"{key}_{j + 1}"] = value[:, j]
            else:
                columns[key] = value
        return pd.DataFrame(columns)


class AnalyzeResult(Result):
    """``sjacert analyze --json``: the certificate of one parameter point; ``certified``."""

    kind = "exact (algebraic) at one parameter point; the beta bound is proven in time (see guarantees())"


class CertifyResult(Result):
    """``sjacert certify --json``: the box verdict by three methods and p* (``p_star``)."""

    kind = "per method: corners and optimized estimate, verified proves (interval branch and bound); p* verified"


class EnvelopeResult(Result):
    """``sjacert envelope --json``: the certificate's margins versus the box size."""

    kind = "per level and column: corners, verified or sampled (see guarantees())"


class DesignResult(Result):
    """``sjacert design --json``; ``scenario`` is the best design as a Scenario."""

    kind = "verified p* per design (interval branch and bound); the validation is sampled"

    @property
    def scenario(self):
        return Scenario._from_layers([(self.files["scenario.toml"].decode(), "<design>")])


class RegionResult(Result):
    """``sjacert region --json``: certified radius and basin versus the scale of k_s."""

    kind = "certified radius: rigorous bounds; basin: found by simulation, sampled (see guarantees())"


class MarginsResult(Result):
    """``sjacert margins --json``: gain, phase, delay and disk margins of the loop's linear part."""

    kind = "numerical: frequency response of the linear part (sign term removed, guard inactive)"


class RobustnessResult(Result):
    """``sjacert robustness --json``: the largest sample period and delay (``.max_sample_period``, ``.max_delay``)."""

    kind = "sampled: Monte Carlo cases (count, seed) at values found by doubling and bisection; nothing is proven"


class FalsifyResult(Result):
    """``sjacert falsify --json``: the worst case found by search (``.worst.value``, ``.worst.toml``)."""

    kind = "optimized: a case found by search; nothing is proven about the cases not tried"


class OptimizeResult(Result):
    """``sjacert optimize --json``; ``gains_toml`` is the optimized gains as a TOML fragment."""

    kind = "optimized over sampled cases (no proof)"

    @property
    def gains_toml(self):
        return self.files["gains.toml"].decode()


class IdentifyResult(Result):
    """``sjacert identify --json``: θ1, θ2 per array with intervals; ``box_toml`` (with
    ``box=True`` and a formed box) is the identified box as a TOML fragment for ``--config``."""

    kind = "statistical (confidence intervals at the stated level)"

    @property
    def box_toml(self):
        content = self.files.get("box.toml")
        return content.decode() if content is not None else None


class ReviewResult(Result):
    """``sjacert review --json``: certificate.json (``summary``, ``verdicts``, ...)."""

    kind = "per verdict: exact, verified, optimized or sampled (see guarantees())"

    @property
    def certificate(self):
        return self.to_dict()


# ---- commands --------------------------------------------------------------------------------

def simulate(s, *, record=True, case=None, seed=None, deviation=None, allow_unstable_step=False, progress=None):
    """Simulates the closed loop at the scenario's true parameters (``sjacert simulate``).

    ``record=True`` keeps the time series (``.t``, ``.e``, ...) at the configuration's
    ``simulation.record_interval`` (as ``simulate --out``); ``record=False`` gives the summary
    alone through the batched kernel (as ``simulate`` without ``--out``).  ``case=K`` replays
    Monte Carlo case K of the study of ``seed`` and ``deviation`` (as ``--case K``)."""
    c = _configuration(s)
    text, series, warning = _core.simulate(c, bool(record), bool(allow_unstable_step), case, _seed("seed", seed),
                                           _finite("deviation", deviation), progress)
    if warning:
        warnings.warn(warning, stacklevel=2)
    return SimulationResult(text, series)


def monte_carlo(s, cases=None, seed=None, *, deviation=None, threads=0, target_pfail=None, confidence=None,
                allow_unstable_step=False, out=None, force=False, progress=None):
    """Monte Carlo over the uncertain SJA parameters (``sjacert montecarlo``).

    ``cases`` and ``seed`` default to the configuration's; case k draws from the stream
    (seed, k) alone, so no number depends on ``threads``.  ``target_pfail=P`` runs rounds until
    the Clopper–Pearson bound is below P (as ``--target-pfail``).  ``out=DIR`` writes what
    ``--out DIR`` writes."""
    c = _configuration(s)
    text, files = _core.monte_carlo(c, cases, _seed("seed", seed), _finite("deviation", deviation), _threads(threads),
                                    bool(allow_unstable_step), _finite("target_pfail", target_pfail),
                                    _finite("confidence", confidence), out is not None, progress)
    r = MonteCarloResult(text, _files(files))
    if out is not None:
        _write_outputs(out, r.files, force)
    return r


def analyze(s, *, deviation=None, theta1=None, theta2=None):
    """The certificate of one parameter point (``sjacert analyze``): θ̂, or θ* = θ̂·(1 + d) for
    ``deviation=d`` (one per array), or ``theta1`` and ``theta2`` given."""
    c = _configuration(s)
    text, _ = _core.analyze(c, _floats("deviation", deviation), _floats("theta1", theta1), _floats("theta2", theta2))
    return AnalyzeResult(text)


def certify(s, *, deviation=None, tolerance=1e-4, max_boxes=400_000, progress=None):
    """The box verdict (corners, optimized, verified) and p* (``sjacert certify``)."""
    c = _configuration(s)
    text, _ = _core.certify(c, _finite("deviation", deviation), float(_finite("tolerance", tolerance)),
                            int(max_boxes), progress)
    return CertifyResult(text)


def envelope(s, *, max_deviation=None, steps=None, samples=None, seed=None, simulate=False, cases=None, threads=0,
             allow_unstable_step=False, progress=None):
    """The certificate's margins versus the box size p (``sjacert envelope``)."""
    c = _configuration(s)
    text, _ = _core.envelope(c, _finite("max_deviation", max_deviation), steps, samples, _seed("seed", seed), bool(simulate), cases,
                             _threads(threads), bool(allow_unstable_step), progress)
    return EnvelopeResult(text)


def design(s, *, orderings=True, allocation=True, validate=True, cases=None, seed=None, evaluations=None, threads=0,
           allow_unstable_step=False, out=None, force=False, progress=None):
    """State orderings and an allocation K that enlarge p* (``sjacert design``)."""
    c = _configuration(s)
    text, files = _core.design(c, bool(orderings), bool(allocation), bool(validate), cases, _seed("seed", seed), evaluations,
                               _threads(threads), bool(allow_unstable_step), progress)
    r = DesignResult(text, _files(files))
    if out is not None:
        _write_outputs(out, r.files, force)
    return r


def region(s, *, ks_scale=None, axis=None, directions=None, beta_margin=None, deviation=None, basin=True, threads=0,
           out=None, force=False, progress=None):
    """Attraction region versus k_s (``sjacert region``): ``ks_scale=(a, b, steps)`` log-spaced
    scales of k_s (as ``--ks-scale a:b:steps``), ``axis`` 1-based, ``basin=False`` as
    ``--no-basin``."""
    c = _configuration(s)
    if ks_scale is not None:
        a, b, n = ks_scale
        ks_scale = (_finite("ks_scale", a), _finite("ks_scale", b), int(n))
    text, files = _core.region(c, ks_scale, axis, directions, _finite("beta_margin", beta_margin),
                               _floats("deviation", deviation), _threads(threads), bool(basin), progress)
    r = RegionResult(text, _files(files))
    if out is not None:
        _write_outputs(out, r.files, force)
    return r


def margins(s, *, frequencies=None):
    """Classical margins of the loop's linear part broken at the plant input, at θ̂ and the
    corners of the θ1 box (``sjacert margins``)."""
    c = _configuration(s)
    if frequencies is not None and (isinstance(frequencies, bool) or not isinstance(frequencies, (int, np.integer))):
        raise TypeError(f"frequencies: expected an integer, got {type(frequencies).__name__} {frequencies!r}")
    text, _ = _core.margins(c, None if frequencies is None else int(frequencies))
    return MarginsResult(text)


def robustness(s, *, cases=None, period_limit=None, delay_limit=None, bisections=None, threads=None):
    """The largest sample period and the largest transport delay of the controller at which
    every case of a small Monte Carlo set still converges (``sjacert robustness``); seconds."""
    c = _configuration(s)
    for name, v in (("cases", cases), ("bisections", bisections)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, np.integer))):
            raise TypeError(f"{name}: expected an integer, got {type(v).__name__} {v!r}")
    text, _ = _core.robustness(c, None if cases is None else int(cases), _finite("period_limit", period_limit),
                               _finite("delay_limit", delay_limit), None if bisections is None else int(bisections),
                               _threads(threads))
    return RobustnessResult(text)


def falsify(s, measure="tail_error", *, budget=None, seed=None, gust_factor=None, initial_error=None,
            reference_factor=None, allow_unstable_step=False, out=None, force=False):
    """The worst case found by search over θ in the box, the gust, the initial error and the
    reference amplitude (``sjacert falsify``); ``measure``: tail_error, tracking_integral,
    peak_u, peak_v or clipped_time.  ``out=DIR`` writes falsify.json, falsify_worst.toml (the
    layer that makes this scenario the worst case) and its figures."""
    c = _configuration(s)
    if not isinstance(measure, str):
        raise TypeError(f"measure: expected a string, got {type(measure).__name__} {measure!r}")
    text, files = _core.falsify(c, measure, budget, _seed("seed", seed), _finite("gust_factor", gust_factor),
                                _finite("initial_error", initial_error), _finite("reference_factor", reference_factor),
                                bool(allow_unstable_step))
    r = FalsifyResult(text, _files(files))
    if out is not None:
        _write_outputs(out, r.files, force)
    return r


def optimize(s, *, budget=None, train_cases=None, validate_cases=None, validate_seed=None, deviation=None,
             algorithm=None, seed=None, threads=0, allow_unstable_step=False, out=None, force=False, progress=None):
    """Optimizes k_s, β, γ on training cases and validates on held-out ones (``sjacert
    optimize``); ``algorithm="crs2+bobyqa"`` (GLOBAL+LOCAL, or one stage alone)."""
    c = _configuration(s)
    text, files = _core.optimize(c, budget, train_cases, validate_cases, _seed("validate_seed", validate_seed), _finite("deviation", deviation),
                                 algorithm, _seed("seed", seed), _threads(threads), bool(allow_unstable_step),
                                 progress)
    r = OptimizeResult(text, _files(files))
    if out is not None:
        _write_outputs(out, r.files, force)
    return r


def _bench_csv(bench, directory):
    """Bench data given as arrays (array index from 1, v, u[, weight]) as a CSV file."""
    columns = [np.asarray(c).ravel() for c in bench]
    if len(columns) not in (3, 4) or len({len(c) for c in columns}) != 1:
        raise BadInput("bench: expected a file name or equal-length arrays (array, v, u[, weight])")
    path = os.path.join(directory, "bench.csv")
    with open(path, "w", encoding="utf-8") as f:
        f.write("array,v,u" + (",weight" if len(columns) == 4 else "") + "\n")
        for row in zip(*columns):
            f.write(",".join([str(int(row[0]))] + [repr(float(x)) for x in row[1:]]) + "\n")
    return path


def _flight_csv(flight, directory):
    """A flight log given as arrays (t: K, x: K×n, v: K×m) as a CSV file."""
    if isinstance(flight, dict):
        flight = (flight["t"], flight["x"], flight["v"])
    t, x, v = (np.asarray(a, dtype=float) for a in flight)
    x, v = np.atleast_2d(x), np.atleast_2d(v)
    if t.ndim != 1 or x.shape[0] != t.size or v.shape[0] != t.size:
        raise BadInput(f"flight: expected t (K), x (K×n) and v (K×m); got shapes {t.shape}, {x.shape}, {v.shape}")
    path = os.path.join(directory, "flight.csv")
    header = ["t"] + [f"x{i + 1}" for i in range(x.shape[1])] + [f"v{j + 1}" for j in range(v.shape[1])]
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(header) + "\n")
        for k in range(t.size):
            f.write(",".join(repr(float(a)) for a in [t[k], *x[k], *v[k]]) + "\n")
    return path


def identify(s, *, bench=None, flight=None, loss=None, loss_scale=None, level=None, variance_ratio=None, theta2=None,
             gust_scale=None, box=False):
    """Identifies θ1, θ2 per array with intervals (``sjacert identify``) from bench data or a
    flight log: a CSV file name, or arrays — ``bench=(array, v, u[, weight])`` (array index from
    1), ``flight=(t, x, v)`` (as ``simulate`` records them: ``flight=(r.t, r.x, r.v)``).
    ``box=True`` forms the identified box (as ``--box-out``; its TOML in ``.box_toml``)."""
    c = _configuration(s)
    with tempfile.TemporaryDirectory(prefix="sjacert-identify-") as d:
        if bench is not None and not isinstance(bench, (str, os.PathLike)):
            bench = _bench_csv(bench, d)
        if flight is not None and not isinstance(flight, (str, os.PathLike)):
            flight = _flight_csv(flight, d)
        text, files = _core.identify(c, os.fspath(bench) if bench is not None else "",
                                     os.fspath(flight) if flight is not None else "", loss,
                                     _finite("loss_scale", loss_scale), _finite("level", level),
                                     _finite("variance_ratio", variance_ratio), theta2, gust_scale, bool(box))
    return IdentifyResult(text, _files(files))


def review(s, out=None, *, quick=False, skip=(), threads=0, force=False, allow_unstable_step=False, progress=None):
    """The design review (``sjacert review``): every analysis on the scenario; with ``out=DIR``
    writes report.html, certificate.json, figures/ and data/ as ``--out DIR`` does."""
    c = _configuration(s)
    if isinstance(skip, str):
        skip = [x for x in skip.split(",") if x]
    text, files = _core.review(c, bool(quick), list(skip), _threads(threads), out is not None,
                               bool(allow_unstable_step), progress)
    r = ReviewResult(text, _files(files))
    if out is not None:
        _write_outputs(out, r.files, force)
    return r
