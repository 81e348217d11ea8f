"""gearsweep from Python: the Rust library of gearsweep (gear pair, shafts, journal
bearings, Newmark + Newton dynamics, the sweep runner and its result files) behind
functions that mirror the CLI commands and their JSON keys (units in every name).

    >>> import gearsweep as gs
    >>> rig = gs.load_config()                       # the paper's spur rig
    >>> r = gs.run(rig, speed_rad_s=300)             # gearsweep run --speed-rad-s 300 --json
    >>> r.dynamic_coefficient, r.bearings[0].temperature_c
    >>> df = gs.speed_sweep(rig, from_=100, to=400, step=50)
    >>> res = gs.sweep("configs/sweeps/paper-fig4.json", out="out/fig4")

Nothing is computed in Python: every function calls the Rust library as the matching
command does (``gearsweep._native``), with the GIL released while cases run.
``calibrate`` and ``optimize`` are the CLI's library calls into the same files.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Union

import numpy as np
import pandas as pd

from . import _native
from ._errors import CaseFailed, ConfigError, GearsweepError

__version__ = _native.__version__
__all__ = [
    "Rig", "Record", "Result", "ConfigError", "CaseFailed", "GearsweepError",
    "load_config", "geometry", "mesh", "modes", "bearing", "run", "speed_sweep",
    "sweep", "load_results", "export_csv", "export_parquet", "calibrate", "optimize",
]

PathLike = Union[str, "os.PathLike[str]"]


class Record(dict):
    """A JSON object of the CLI's output: a dict whose keys are also attributes
    (``r.dte_rms_um`` is ``r["dte_rms_um"]``); nested objects are Records too."""

    def __init__(self, data: Mapping[str, Any]) -> None:
        super().__init__({k: _wrap(v) for k, v in data.items()})

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def __dir__(self) -> list:
        return sorted(set(super().__dir__()) | set(self.keys()))

    def to_dict(self) -> dict:
        """The plain JSON value (dicts and lists)."""
        return json.loads(json.dumps(self))


def _wrap(v: Any) -> Any:
    if isinstance(v, dict):
        return Record(v)
    if isinstance(v, list):
        return [_wrap(x) for x in v]
    return v


class Rig:
    """A validated rig config (the JSON of ``configs/paper-spur.json``; every key
    carries its unit in its name). Made by :func:`load_config`; immutable: use
    :meth:`with_values` for a variant."""

    __slots__ = ("_json",)

    def __init__(self, _canonical_json: str) -> None:
        self._json = _canonical_json

    @property
    def name(self) -> str:
        """The rig's ``name``."""
        return self.to_dict()["name"]

    def to_dict(self) -> dict:
        """The config as a dict (every key, defaults filled in), as ``json.load`` of a config file."""
        return json.loads(self._json)

    def to_json(self, indent: Optional[int] = 2) -> str:
        """The config as JSON text (loadable by the CLI)."""
        return json.dumps(self.to_dict(), indent=indent)

    def with_values(self, values: Mapping[str, float]) -> "Rig":
        """A new validated rig with ``{dotted.path: number}`` applied, as a sweep spec's
        ``set`` does, e.g. ``{"gears.pinion.tip_relief.amplitude_um": 15,
        "shafts.bearing_spacing_mm": 320}``. Raises :class:`ConfigError` naming the key,
        the value and the rule when a path does not exist or the result is invalid."""
        pairs = [(str(k), float(v)) for k, v in values.items()]
        return Rig(_native.with_values(self._json, pairs))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Rig) and self.to_dict() == other.to_dict()

    def __repr__(self) -> str:
        return f"<gearsweep.Rig {self.name!r}>"


def load_config(path_or_dict: Union[PathLike, Mapping[str, Any], Rig, None] = None, *,
                builtin: Optional[str] = None) -> Rig:
    """Loads and validates a rig config.

    Args:
        path_or_dict: a config file (JSON, or a REXS model ``.rexsj``/``.rexs``,
            imported strictly), a dict of the config's JSON, or a :class:`Rig`.
            None: the built-in paper spur rig (as every CLI command without CONFIG).
        builtin: ``"paper_spur"`` or ``"paper_helical"`` (instead of a path).

    Raises:
        ConfigError: with ``key`` (dotted path), ``value`` and ``rule``.
    """
    if builtin is not None:
        return Rig(_native.builtin_config(builtin))
    if path_or_dict is None:
        return Rig(_native.builtin_config("paper_spur"))
    if isinstance(path_or_dict, Rig):
        return path_or_dict
    if isinstance(path_or_dict, Mapping):
        return Rig(_native.validate_config(json.dumps(dict(path_or_dict))))
    text, notes = _native.read_config(os.fspath(path_or_dict))
    for n in notes:
        import warnings
        warnings.warn(f"gearsweep import: {n}", stacklevel=2)
    return Rig(text)


def _rig(rig: Union[Rig, PathLike, Mapping[str, Any], None]) -> str:
    return load_config(rig)._json


def geometry(rig: Union[Rig, PathLike, Mapping[str, Any], None] = None) -> Record:
    """``gearsweep geometry --json``: ISO 21771 geometry of the pair (lengths in mm,
    angles in degrees), contact ratios, the model's mean mesh stiffness and ISO 6336-1
    c_γα and c′ (N/(mm·µm)) at the config's torque."""
    return Record(json.loads(_native.geometry(_rig(rig))))


def mesh(rig: Union[Rig, PathLike, Mapping[str, Any], None] = None, torque_n_m: Optional[float] = None,
         positions: int = 64) -> Record:
    """``gearsweep mesh --json``: quasi-static loaded analysis of the rigid gears over one
    mesh period at ``torque_n_m`` (brake torque C_r, N·m; the config's by default) at
    ``positions`` roll positions: transmission error (µm), mesh stiffness (N/m),
    teeth in contact, root stress ratios per gauge."""
    return Record(json.loads(_native.mesh(_rig(rig), torque_n_m, positions)))


def modes(rig: Union[Rig, PathLike, Mapping[str, Any], None] = None, bearing_stiffness_n_per_m: float = 1e8,
          spacing_mm: Optional[float] = None, count: int = 15, max_speed_rad_s: float = 1000.0) -> Record:
    """``gearsweep modes --json``: natural modes of the rig on linear isotropic bearings of
    ``bearing_stiffness_n_per_m`` (N/m) at bearing spacing ``spacing_mm`` (mm; the
    config's by default) with the averaged mesh: ``frequencies_hz``, per-mode kinds and
    energy shares, and the tooth critical speeds (pinion, rad/s) up to ``max_speed_rad_s``."""
    return Record(json.loads(_native.modes(_rig(rig), bearing_stiffness_n_per_m, spacing_mm, count,
                                           max_speed_rad_s)))


def bearing(diameter_mm: float, length_mm: float, clearance_um: float, speed_rad_s: float, *,
            load_n: Optional[float] = None, load_angle_deg: Optional[float] = None,
            eccentricity: Optional[float] = None, viscosity_pa_s: Optional[float] = None,
            lubricant: Optional[str] = None, supply_temp_c: Optional[float] = None,
            heat_to_oil: Optional[float] = None, groove_width_deg: Optional[float] = None,
            supply_pressure_bar: Optional[float] = None, nodes: Optional[int] = None) -> Record:
    """``gearsweep bearing --json``: one plain journal bearing (bore ``diameter_mm``,
    ``length_mm``, radial ``clearance_um``, journal ``speed_rad_s``) under ``load_n`` (N,
    at ``load_angle_deg`` from +x, default −90 = down) or at a given ``eccentricity``
    ratio: thermal and static equilibrium, film (µm), pressure (MPa), friction (N·m, W),
    side flow (l/min), stiffness (N/m) and damping (N·s/m) matrices. ``viscosity_pa_s``
    makes it isoviscous; else ``lubricant`` (``iso-vg-100``) at ``supply_temp_c`` (44.85 °C)
    with ``heat_to_oil`` (0.8) of the friction power to the oil."""
    return Record(json.loads(_native.bearing(
        diameter_mm, length_mm, clearance_um, speed_rad_s, load_n, load_angle_deg, eccentricity,
        viscosity_pa_s, lubricant, supply_temp_c, heat_to_oil, groove_width_deg, supply_pressure_bar,
        nodes)))


class Result(Record):
    """One dynamic case: the JSON of ``gearsweep run --json`` (``dynamic_coefficient``
    per gauge, ``dte_rms_um``, ``bearings[i].temperature_c``, ``status``, ``backend``…)
    as keys and attributes, and with ``history=True`` the time history of the output
    window as NumPy arrays in :attr:`history`: ``time_s``, ``mesh_position`` (mesh
    periods), ``dte_um``, ``mesh_force_n`` (1-D), ``root_stress_ratio`` (steps × gauges)
    and ``journals_um`` (steps × 2 per journal bearing: x, y of the listed ``bearings``,
    B1–B4 on the paper's rigs)."""

    history: Optional[Dict[str, np.ndarray]]

    def __init__(self, data: Mapping[str, Any], history: Optional[Dict[str, np.ndarray]] = None) -> None:
        super().__init__(data)
        object.__setattr__(self, "history", history)

    @property
    def ok(self) -> bool:
        """``status == "ok"``."""
        return self["status"] == "ok"


def _reason(status: str) -> str:
    return status[len("failed: "):] if status.startswith("failed: ") else status


def run(rig: Union[Rig, PathLike, Mapping[str, Any], None] = None, speed_rad_s: Optional[float] = None, *,
        torque_n_m: Optional[float] = None, backend: str = "auto", history: bool = False,
        mesh_periods: Optional[int] = None, check: bool = True) -> Result:
    """``gearsweep run --json``: one dynamic case at pinion speed ``speed_rad_s`` (rad/s)
    and brake torque ``torque_n_m`` (N·m; the config's by default): static start,
    Newmark + Newton with the Reynolds bearings and unilateral mesh contact.

    Args:
        backend: ``"cpu"``, ``"gpu"`` or ``"auto"`` (a hardware GPU when there is one).
        history: also return the time history (:attr:`Result.history`, NumPy arrays).
        mesh_periods: mesh periods simulated (overrides ``simulation.mesh_periods``;
            the output window keeps its share).
        check: raise :class:`CaseFailed` when the case fails (else return it with its status).
    """
    text, hist = _native.run(_rig(rig), speed_rad_s, torque_n_m, mesh_periods, backend, history)
    arrays = None
    if hist is not None:
        arrays = {}
        for name, rows in hist:
            a = np.asarray(rows, dtype=float)
            arrays[name] = a[:, 0] if a.ndim == 2 and name not in ("root_stress_ratio", "journals_um") else a
    r = Result(json.loads(text), arrays)
    if check and not r.ok:
        raise CaseFailed(_reason(r.status), r)
    return r


def _frame(columns: list, values: list, arrow: Optional[bool] = None) -> pd.DataFrame:
    """A DataFrame from named columns (None = missing); Arrow-backed when pyarrow is installed."""
    if arrow is None:
        try:
            import pyarrow  # noqa: F401
            arrow = True
        except ImportError:
            arrow = False
    if arrow:
        import pyarrow as pa
        table = pa.table({c: pa.array(v) for c, v in zip(columns, values)})
        return table.to_pandas(types_mapper=pd.ArrowDtype)
    data = {}
    for c, v in zip(columns, values):
        if all(x is None or isinstance(x, (int, float)) for x in v) and any(isinstance(x, float) for x in v):
            data[c] = pd.Series([np.nan if x is None else x for x in v], dtype="float64")
        else:
            data[c] = pd.Series(v)
    return pd.DataFrame(data)


def speed_sweep(rig: Union[Rig, PathLike, Mapping[str, Any], None] = None, from_: float = 50.0,
                to: float = 700.0, step: float = 10.0, *, torque_n_m: Optional[float] = None,
                mesh_periods: Optional[int] = None, backend: str = "auto") -> pd.DataFrame:
    """``gearsweep speed-sweep``: the dynamic cases at pinion speeds ``from_``..=``to`` by
    ``step`` (rad/s), one batch, as a DataFrame with the columns of its ``results.csv``
    (``speed_rad_s``, ``dynamic_coefficient_max``, ``dynamic_coefficient_g1``…,
    ``b1_temperature_c``…). The full results (as :func:`run` returns) are in
    ``df.attrs["results"]``. Failed speeds stay as rows with their ``status``."""
    cols, values, results = _native.speed_sweep(_rig(rig), from_, to, step, torque_n_m, mesh_periods, backend)
    df = _frame(cols, values)
    df.attrs["results"] = [Result(r) for r in json.loads(results)]
    return df


def sweep(spec_or_path: Union[PathLike, Mapping[str, Any]], out: Optional[PathLike] = None, *,
          resume: bool = True, backend: str = "auto", progress: bool = True, batch_size: Optional[int] = None,
          shard: Optional[str] = None, yes: bool = False) -> pd.DataFrame:
    """``gearsweep sweep SPEC --out DIR``: runs a sweep spec (a JSON file or its dict; see
    ``docs/sweeps.md``) with the CLI's runner into the same files (``DIR/manifest.json``,
    ``DIR/results.jsonl``, one line per case, fsynced per batch), then returns
    :func:`load_results` of ``DIR``; ``df.attrs["summary"]`` holds the run summary.

    Args:
        out: result directory; ``gearsweep-out/<spec name>`` by default.
        resume: continue a directory of the same spec (finished cases are skipped);
            a directory of another spec is refused either way.
        backend: ``"cpu"``, ``"gpu"`` or ``"auto"``.
        progress: progress on stderr.
        batch_size: cases per lockstep batch (the spec's, or 2 × cores).
        shard: ``"i/n"``: run slice i of n.
        yes: run a sweep of more cases than the confirmation limit.

    Ctrl-C stops after the batch in flight (its cases are kept) and raises
    KeyboardInterrupt; call again to resume. Failed cases are rows with ``status``
    ``"failed"`` and their ``failure_reason``; the sweep goes on.
    """
    if isinstance(spec_or_path, Mapping):
        text, spec_dir = json.dumps(dict(spec_or_path)), os.getcwd()
    else:
        p = Path(spec_or_path)
        try:
            text = p.read_text()
        except OSError as e:
            raise GearsweepError(f"cannot read sweep spec {p}: {e}") from e
        spec_dir = str(p.parent)
    summary, outdir = _native.sweep(text, spec_dir, None if out is None else os.fspath(out), resume, backend,
                                    progress, batch_size, shard, yes)
    df = load_results(outdir)
    df.attrs["summary"] = json.loads(summary)
    df.attrs["dir"] = outdir
    return df


def calibrate(spec_path: PathLike, out: Optional[PathLike] = None, *, resume: bool = False,
              backend: str = "auto", progress: bool = True, figures: bool = True) -> Record:
    """``gearsweep calibrate SPEC --out DIR``: identifies a rig's unknowns within the
    bounds of a calibration spec (a JSON file; see ``docs/calibration.md``) with the CLI's
    library call, into the same files: ``DIR/candidates.jsonl`` (every candidate,
    resumable), ``DIR/calibrated.json`` (the config with a ``calibration`` provenance
    block), ``DIR/report.json`` and ``report.md`` (misfit per target, identifiability per
    parameter), figures.

    Args:
        out: result folder; ``gearsweep-out/calibrate/<spec name>`` by default.
        resume: continue a calibration in ``out`` (candidates already logged are not rerun).
        backend: ``"cpu"``, ``"gpu"`` or ``"auto"`` for the dynamic runs.
        progress: progress on stderr.
        figures: write ``convergence`` and ``runups`` (PNG + SVG).

    Returns the result as a :class:`Record`: ``best`` (``values`` in the parameters'
    units, in spec order, ``misfit`` as a weighted mean square in tolerances, per-target
    outcomes), ``convergence``, ``identifiability`` (per parameter), ``evaluated``,
    ``dynamic_cases_run``, ``wall_s``, ``backend``; plus ``dir`` and ``calibrated`` (the
    calibrated config as a :class:`Rig`). Bad specs raise :class:`GearsweepError` naming
    the key and the value.
    """
    result, outdir = _native.calibrate(os.fspath(spec_path), None if out is None else os.fspath(out), resume,
                                       backend, progress, figures)
    r = json.loads(result)
    r["dir"] = outdir
    rec = Record(r)
    calibrated = Path(outdir) / "calibrated.json"
    if calibrated.exists():
        dict.__setitem__(rec, "calibrated", load_config(calibrated))
    return rec


def load_results(dir: PathLike, *, arrow: Optional[bool] = None) -> pd.DataFrame:
    """A sweep's result directory as a DataFrame: one row per case in case order, the
    columns of ``gearsweep export DIR --csv`` (``case_id``, ``index``, the swept config
    paths, ``status``, ``failure_reason``, ``backend``, ``wall_time_s``, then the outputs
    flattened to dotted names: ``dynamic_coefficient.0``, ``bearings.2.temperature_c``).
    Arrow-backed dtypes when pyarrow is installed (``arrow=False``: NumPy dtypes)."""
    cols, values = _native.load_results(os.fspath(dir))
    return _frame(cols, values, arrow)


def export_csv(dir: PathLike, out: Optional[PathLike] = None) -> Path:
    """``gearsweep export DIR --csv [--out FILE]``; returns the file written."""
    target = Path(out) if out is not None else Path(dir) / "results.csv"
    _native.export_csv(os.fspath(dir), os.fspath(target))
    return target


def export_parquet(dir: PathLike, out: Optional[PathLike] = None) -> Path:
    """``gearsweep export DIR --parquet [--out FILE]``: one row per case, inputs as columns,
    outputs per gauge (``dynamic_coefficient.PA1``) and per bearing
    (``bearings.B1.temperature_c``), vectors as list columns; returns the file written."""
    target = Path(out) if out is not None else Path(dir) / "results.parquet"
    _native.export_parquet(os.fspath(dir), os.fspath(target))
    return target




def optimize(spec_path: PathLike, out: Optional[PathLike] = None, *, resume: bool = False,
             backend: str = "auto", progress: bool = True, figures: bool = True) -> Record:
    """``gearsweep optimize SPEC --out DIR``: design optimisation of an optimisation spec
    (a JSON file; see ``docs/optimize.md``) with the CLI's library call, into the same
    files: ``DIR/candidates.jsonl`` (every candidate, resumable), ``DIR/best.json`` (one
    objective) or ``pareto.csv``/``pareto.json`` (two), ``report.json``, ``report.md``,
    figures.

    Args:
        out: result folder; ``gearsweep-out/optimize/<spec name>`` by default.
        resume: continue an optimisation in ``out`` (candidates already logged are not rerun).
        backend: ``"cpu"``, ``"gpu"`` or ``"auto"`` for the dynamic runs.
        progress: progress on stderr.
        figures: write ``convergence``, ``pareto`` and ``curve`` (PNG + SVG).

    Returns the result as a :class:`Record`: ``baseline`` and ``best`` (``values`` in
    spec order, ``objectives``, ``constraints``, ``status``, ``reason``), ``pareto``,
    ``convergence``, ``evaluations``, ``stopped_by``, ``dynamic_cases_run``, ``wall_s``,
    ``backend``; plus ``dir`` and, with one objective, ``best_rig`` (``best.json`` as a
    :class:`Rig`). Bad specs raise :class:`GearsweepError` naming the key and the value.
    """
    result, outdir = _native.optimize(os.fspath(spec_path), None if out is None else os.fspath(out), resume,
                                      backend, progress, figures)
    r = json.loads(result)
    r["dir"] = outdir
    rec = Record(r)
    best = Path(outdir) / "best.json"
    if best.exists():
        dict.__setitem__(rec, "best_rig", load_config(best))
    return rec
