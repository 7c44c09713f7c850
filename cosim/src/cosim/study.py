"""Study files: what a design study runs, expanded into one `Run` per simulation.

A study file is TOML. Top-level keys are the defaults of every series; each `[[series]]`
table overrides them (a file without `[[series]]` is one series named after the study)::

    name = "quarter_car_tradeoff"
    ssp = "QuarterCar_passive_random.ssp"   # in dist/ (or relative to the study file)
    stop_time = 20.0                        # default: the SSP's DefaultExperiment stopTime
    metrics_from = 2.0                      # statistics of recorded signals from this time [s]
    metrics = [
        "plant.body.aw",                    # an output's value at the stop time (online metric)
        "rms(plant.front.f_tyre_dyn)",      # rms | mean | std | min | max | maxabs | final
        "rms(plant.front.deflection)",
    ]
    [set]                                   # fixed parameters of every run
    "plant.metrics_start" = 2.0
    [seeds]                                 # Monte Carlo: every design point x every seed
    parameters = ["road.seed"]              # all set to the same seed
    values = [1, 2, 3]                      # or count = 3 (seeds 1..3)

    [[series]]
    name = "passive"
    design = "grid"                         # grid | zip | random | lhs
    [series.parameters]
    "damper.c_bound" = [1000.0, 2000.0]     # a list of values ...
    "damper.c_rebound" = {min = 500.0, max = 8000.0, num = 5, log = true}  # ... or a range
    [[series]]
    name = "skyhook"
    ssp = "QuarterCar_skyhookcont_random.ssp"
    fmus = {controller = "Groundhook.fmu"}  # swap a component's FMU (from dist/)
    design = "lhs"
    samples = 20                            # random / lhs
    design_seed = 7
    [series.parameters]
    "controller.c_sky" = {min = 1000.0, max = 30000.0, log = true}
    # A design variable without a dot scales several parameters at once:
    # damping = {values = [0.5, 1, 2], scales = {"bike.front.c_bound" = 550.0, "bike.rear.c_bound" = 1100.0}}

Every run's content key is the SHA-256 of the SSP's and every used FMU's SHA-256, its
parameter values, its seed and its stop time: an interrupted study resumed with the same
file runs only the keys its result file does not hold yet.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import pathlib
import re
import tomllib

import numpy as np

DESIGNS = ("grid", "zip", "random", "lhs")
STATISTICS = ("rms", "mean", "std", "min", "max", "maxabs", "final")
_STAT = re.compile(r"^\s*([a-z]+)\s*\(\s*([A-Za-z_][\w.\[\]]*)\s*\)\s*$")
_SERIES_KEYS = {"name", "ssp", "stop_time", "metrics_from", "metrics", "set", "seeds", "design", "samples",
                "design_seed", "parameters", "fmus"}


class StudyError(ValueError):
    """A study file that cannot be run as written (the message names the key)."""


@dataclasses.dataclass(frozen=True)
class Metric:
    """One column of the results: `statistic` of `signal` ("component.variable")."""

    text: str
    statistic: str
    signal: str

    @staticmethod
    def parse(text):
        m = _STAT.match(text)
        if m:
            stat, signal = m.group(1), m.group(2)
            if stat not in STATISTICS:
                raise StudyError(f"metric {text!r}: unknown statistic {stat!r} (one of {', '.join(STATISTICS)})")
        else:
            stat, signal = "final", text.strip()
        if "." not in signal:
            raise StudyError(f"metric {text!r}: the signal must be 'component.variable'")
        return Metric(text.strip(), stat, signal)


@dataclasses.dataclass
class Run:
    """One simulation: the SSP, FMU swaps, parameter values and what to measure."""

    study: str
    series: str
    ssp: str  # absolute path
    fmus: dict  # component -> absolute FMU path replacing the SSP's
    parameters: dict  # "component.variable" -> value (design + fixed + seed)
    design: dict  # design variable -> value (the columns of the results)
    seed: int | None
    stop_time: float | None
    metrics_from: float
    metrics: list  # of metric texts
    key: str = ""


def sha256_file(path, _cache={}):
    path = pathlib.Path(path).resolve()
    stat = path.stat()
    tag = (str(path), stat.st_size, stat.st_mtime_ns)
    if tag not in _cache:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
        _cache[tag] = h.hexdigest()
    return _cache[tag]


def _plain(value):
    """A JSON-stable form of a parameter value (numpy scalars as Python numbers)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    return str(value)


def content_key(ssp_sha, fmu_shas, parameters, seed, stop_time):
    text = json.dumps(
        {"ssp": ssp_sha, "fmus": fmu_shas, "parameters": {k: _plain(v) for k, v in sorted(parameters.items())},
         "seed": seed, "stop_time": stop_time},
        sort_keys=True,
    )
    return hashlib.sha256(text.encode()).hexdigest()


def _levels(name, spec, design, samples, where):
    """Grid/zip: the list of values of one design variable."""
    if isinstance(spec, list):
        if not spec:
            raise StudyError(f"{where}: parameter {name!r} has an empty list")
        return spec
    if isinstance(spec, dict) and "values" in spec:
        return list(spec["values"])
    if isinstance(spec, dict) and "min" in spec and "max" in spec:
        num = spec.get("num")
        if num is None:
            raise StudyError(f"{where}: parameter {name!r}: a {design} design needs `num` with min/max (or a list)")
        lo, hi = float(spec["min"]), float(spec["max"])
        if spec.get("log"):
            if lo <= 0 or hi <= 0:
                raise StudyError(f"{where}: parameter {name!r}: log range needs min, max > 0")
            return [float(x) for x in np.geomspace(lo, hi, int(num))]
        return [float(x) for x in np.linspace(lo, hi, int(num))]
    raise StudyError(f"{where}: parameter {name!r}: expected a list of values, {{values = [...]}} or {{min, max[, num, log]}}")


def _unit_samples(design, n, dims, seed):
    """n points in [0, 1)^dims: independent uniform (random) or a Latin hypercube (lhs, one
    point in each of the n equal strata of every dimension, strata paired at random)."""
    rng = np.random.default_rng(seed)
    if design == "random":
        return rng.random((n, dims))
    u = np.empty((n, dims))
    for d in range(dims):
        u[:, d] = (rng.permutation(n) + rng.random(n)) / n
    return u


def _design_points(series, where):
    params = series.get("parameters", {})
    design = series.get("design", "grid")
    if design not in DESIGNS:
        raise StudyError(f"{where}: design {design!r} is not one of {', '.join(DESIGNS)}")
    if not params:
        return [{}]
    names = list(params)
    if design in ("grid", "zip"):
        levels = [_levels(n, params[n], design, None, where) for n in names]
        if design == "grid":
            combos = itertools.product(*levels)
        else:
            lengths = {len(v) for v in levels}
            if len(lengths) != 1:
                raise StudyError(f"{where}: a zip design needs lists of one length, got {dict(zip(names, map(len, levels)))}")
            combos = zip(*levels)
        return [dict(zip(names, c)) for c in combos]
    samples = series.get("samples")
    if not isinstance(samples, int) or samples < 1:
        raise StudyError(f"{where}: a {design} design needs `samples` (a positive integer)")
    u = _unit_samples(design, samples, len(names), series.get("design_seed", 0))
    points = []
    for row in u:
        point = {}
        for name, x in zip(names, row):
            spec = params[name]
            if not (isinstance(spec, dict) and "min" in spec and "max" in spec):
                raise StudyError(f"{where}: parameter {name!r}: a {design} design needs {{min, max[, log]}}")
            lo, hi = float(spec["min"]), float(spec["max"])
            if spec.get("log"):
                value = math.exp(math.log(lo) + x * (math.log(hi) - math.log(lo)))
            else:
                value = lo + x * (hi - lo)
            point[name] = value
        points.append(point)
    return points


def _expand_point(point, params):
    """Design variables -> SSP parameters ("component.variable"); a variable without a dot
    scales its `scales` targets."""
    out = {}
    for name, value in point.items():
        spec = params.get(name)
        if isinstance(spec, dict) and "scales" in spec:
            for target, base in spec["scales"].items():
                out[target] = float(base) * float(value)
        elif "." in name:
            out[name] = value
        else:
            raise StudyError(f"parameter {name!r}: not 'component.variable' and has no `scales`")
    return out


def _seeds(spec, where):
    if not spec:
        return [], [None]
    targets = spec.get("parameters")
    if not targets:
        raise StudyError(f"{where}: [seeds] needs `parameters` (the seed parameters, e.g. ['road.seed'])")
    if "values" in spec:
        values = [int(v) for v in spec["values"]]
    elif "count" in spec:
        first = int(spec.get("first", 1))
        values = list(range(first, first + int(spec["count"])))
    else:
        raise StudyError(f"{where}: [seeds] needs `values` or `count`")
    return list(targets), values


def _settable(fmu_bytes):
    """name -> causality of the variables of an FMU (its modelDescription.xml)."""
    import io
    import xml.etree.ElementTree as ET
    import zipfile

    with zipfile.ZipFile(io.BytesIO(fmu_bytes)) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return {v.get("name"): v.get("causality", "local") for v in root.iter("ScalarVariable")}


def _check_parameters(parameters, ssp_path, component_fmus, swaps, where, _cache={}):
    """Every parameter names a variable its FMU has and lets a master set (before the run,
    so a typo is one clear error, not a study of failed rows)."""
    import zipfile

    for name in parameters:
        comp, variable = name.split(".", 1)
        source = swaps.get(comp) or f"{ssp_path}!{component_fmus[comp]}"
        if source not in _cache:
            if comp in swaps:
                data = pathlib.Path(swaps[comp]).read_bytes()
            else:
                with zipfile.ZipFile(ssp_path) as z:
                    data = z.read(f"resources/{component_fmus[comp]}")
            _cache[source] = _settable(data)
        causality = _cache[source].get(variable)
        fmu = pathlib.Path(swaps[comp]).name if comp in swaps else component_fmus[comp]
        if causality is None:
            raise StudyError(f"{where}: parameter {name!r}: {fmu} has no variable {variable!r}")
        if causality not in ("parameter", "input"):
            raise StudyError(f"{where}: parameter {name!r}: {variable!r} of {fmu} is an {causality}, not a parameter")


def _find_file(name, kind, study_dir, dist):
    for base in (study_dir, dist):
        p = (pathlib.Path(base) / name).resolve()
        if p.exists():
            return p
    raise StudyError(f"{kind} {name!r} not found in {study_dir} or {dist}")


def load(path, dist):
    """The study file at `path` -> (name, [Run]) with content keys; FMU swaps and SSPs are
    looked up next to the study file, then in `dist`."""
    path = pathlib.Path(path)
    try:
        doc = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{path}: {e}") from None
    return expand(doc, path.parent, dist, default_name=path.stem)


def expand(doc, study_dir, dist, default_name="study"):
    from . import ssp as ssp_module  # the SSP reader, for FMU names and the default stop time

    name = doc.get("name", default_name)
    defaults = {k: v for k, v in doc.items() if k not in ("name", "series", "report")}
    unknown = set(defaults) - _SERIES_KEYS
    if unknown:
        raise StudyError(f"study {name}: unknown keys {sorted(unknown)}")
    series_list = doc.get("series") or [{"name": name}]
    runs, seen_series = [], set()
    for i, own in enumerate(series_list):
        unknown = set(own) - _SERIES_KEYS
        where = f"study {name}, series {own.get('name', i)}"
        if unknown:
            raise StudyError(f"{where}: unknown keys {sorted(unknown)}")
        series = dict(defaults)
        series.update(own)
        series["set"] = {**defaults.get("set", {}), **own.get("set", {})}
        series["fmus"] = {**defaults.get("fmus", {}), **own.get("fmus", {})}
        label = series.get("name", f"series{i}")
        if label in seen_series:
            raise StudyError(f"study {name}: series name {label!r} used twice")
        seen_series.add(label)
        if "ssp" not in series:
            raise StudyError(f"{where}: no `ssp`")
        ssp_path = _find_file(series["ssp"], "SSP", study_dir, dist)
        system = ssp_module.read_ssp(ssp_path)
        component_fmus = {c.name: c.fmu for c in system.components}
        swaps = {}
        for comp, fmu in series["fmus"].items():
            if comp not in component_fmus:
                raise StudyError(f"{where}: fmus: {ssp_path.name} has no component {comp!r}")
            swaps[comp] = str(_find_file(fmu, "FMU", study_dir, dist))
        metrics = series.get("metrics") or []
        if not metrics:
            raise StudyError(f"{where}: no `metrics`")
        for m in metrics:
            Metric.parse(m)
        seed_targets, seed_values = _seeds(series.get("seeds"), where)
        ssp_sha = sha256_file(ssp_path)
        # The FMUs a run uses: the SSP's own (inside the archive, covered by its hash) with
        # the swapped ones replaced by theirs.
        fmu_shas = {c: (sha256_file(swaps[c]) if c in swaps else f"{ssp_sha}:{component_fmus[c]}") for c in component_fmus}
        stop = series.get("stop_time")
        stop = float(stop) if stop is not None else None
        for point in _design_points(series, where):
            concrete = _expand_point(point, series.get("parameters", {}))
            for seed in seed_values:
                parameters = dict(series["set"])
                parameters.update(concrete)
                for t in seed_targets:
                    parameters[t] = seed
                for p in parameters:
                    if p.split(".", 1)[0] not in component_fmus:
                        raise StudyError(f"{where}: parameter {p!r}: {ssp_path.name} has no component {p.split('.', 1)[0]!r}")
                _check_parameters(parameters, ssp_path, component_fmus, swaps, where)
                run = Run(
                    study=name, series=label, ssp=str(ssp_path), fmus=swaps, parameters=parameters,
                    design={k: _plain(v) for k, v in point.items()}, seed=seed, stop_time=stop,
                    metrics_from=float(series.get("metrics_from", 0.0)), metrics=list(metrics),
                )
                run.key = content_key(ssp_sha, fmu_shas, parameters, seed, stop)
                runs.append(run)
    keys = [r.key for r in runs]
    if len(set(keys)) != len(keys):
        raise StudyError(f"study {name}: {len(keys) - len(set(keys))} runs are identical (same SSP, FMUs, parameters, seed)")
    return name, runs
