"""``strapdown diagnose``: fault detection, isolation and switch-over on a redundant IMU.

Redundant-block IMU CSV
-----------------------
Header row required, ``#`` comment lines allowed, extra columns ignored::

    t,g1,g2,...,gN,a1,a2,...,aM

``t`` [s] strictly increasing; ``g1..gN`` the angle increments [rad] of the
``N`` single-axis gyros of the gyro block over ``(t_prev, t]``; ``a1..aM`` the
velocity increments [m/s] of the ``M`` accelerometers. Sensor ``i`` (column
``g<i>``) measures ``h_i . dθ`` with ``h_i`` row ``i`` of the block's axis
matrix ``H`` (body axes FRD). The columns must be numbered 1..N (1..M) without
gaps, and ``N``, ``M`` must equal the sizes of the configured blocks. As for
every increment file, the first row's increment is not used.
:func:`write_block_imu` writes this format.

Configuration TOML
------------------
::

    [gyro_block]
    preset = "cone6"            # "triad_skew" | "cone6" | "two_triads", or
    # axes = [[1, 0, 0], ...]   # n >= 4 rows, normalised, no two collinear
    sigma = "3.6e-6 rad"        # noise of one sensor's increment (bare number: rad)

    [accel_block]
    preset = "cone6"
    sigma = "3.3e-5 m/s"        # bare number: m/s

    [detector]
    pfa = 1e-6                  # false-alarm probability per test
    window = 10                 # samples averaged by the parity test
    test = "both"               # energy | mean (bias GLR) | both (each at pfa / 2)

    [navigator]                 # optional, NavigatorConfig options
    coning_samples = 2

Fault injection (test runs)
---------------------------
``--inject "block:sensor:kind:t0:magnitude[:t1]"``: ``block`` is ``gyro`` or
``accel``, ``sensor`` the 1-based column number (``g2`` is sensor 2), ``kind``
one of ``bias, ramp, scale, stuck, noise, spikes, loss``, ``t0`` [s] the
onset, ``magnitude`` in the units of the fault model of
:mod:`strapdown.diagnostics.faults` applied to the increments (a bias is added
to every increment: rad per sample for a gyro), ``t1`` an optional end.
"""
from __future__ import annotations

import json
import pickle
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..config import ConfigError, Spec
from ..config.files import load_config
from ..errors import InputError
from ..io._csv import check_increasing
from ..io._csv_table import CsvTable
from ..io._csv_write import write_csv_atomic
from ..io.atomic import check_output_path
from ..io.trajectory_csv import parse_init, write_trajectory
from ..mechanization.navigator import NavigatorConfig

__all__ = ["BLOCK_NAMES", "DIAGNOSE_SCHEMA", "DiagnoseConfig", "load_diagnose_config", "read_block_imu",
           "write_block_imu", "parse_inject", "make_detector", "make_detectors", "run_diagnose",
           "check_block_geometry"]

#: Block tables of the configuration and their column prefix in the IMU CSV.
BLOCK_NAMES = {"gyro": "g", "accel": "a"}
_SIGMA_UNIT = {"gyro": "rad", "accel": "m/s"}
_FAULT_KINDS = ("bias", "ramp", "scale", "stuck", "noise", "spikes", "loss")


def _block_schema(name: str) -> dict[str, Spec]:
    u = _SIGMA_UNIT[name]
    return {"preset": Spec(type=str, default=None, doc="triad_skew | cone6 | two_triads"),
            "axes": Spec(type=list, default=None, doc="(n, 3) sensor input axes"),
            "name": Spec(type=str, default=name, doc="name of the block in the outputs"),
            "sigma": Spec(unit=u, bare_unit=u, min=0.0, exclusive_min=True,
                          doc=f"noise of one sensor's increment [{u}], > 0")}


#: Schema of the ``diagnose --config`` file: the redundant blocks and the detector.
DIAGNOSE_SCHEMA: dict[str, Any] = {
    "gyro_block": _block_schema("gyro"),
    "accel_block": _block_schema("accel"),
    "detector": {"pfa": Spec(type=float, default=1e-6, min=1e-300, max=0.5,
                             doc="false-alarm probability of one test (one window)"),
                 "window": Spec(type=int, default=10, min=1,
                                doc="window length of the parity test [samples]"),
                 "test": Spec(type=str, default="both", choices=("energy", "mean", "both"),
                              doc="energy: sum of the squared parity vectors (any fault); "
                                  "mean: their mean (a bias step); both: each at pfa/2")},
    "navigator": Spec(type=dict, default=None),
}


class DiagnoseConfig:
    """Validated ``diagnose`` configuration: blocks, noise, detector and navigator options.

    Attributes
    ----------
    blocks : dict
        ``{"gyro": RedundantBlock, "accel": RedundantBlock}``.
    sigma : dict
        Noise σ of one sensor's increment per block [rad], [m/s].
    pfa, window, test
        Parity detector options (:class:`~strapdown.diagnostics.parity.ParityDetector`).
    navigator : NavigatorConfig
    """

    def __init__(self, blocks: dict[str, Any], sigma: dict[str, float], pfa: float,
                 window: int, navigator: NavigatorConfig, source: str | None = None,
                 test: str = "both") -> None:
        self.blocks, self.sigma = blocks, sigma
        self.pfa, self.window, self.test = float(pfa), int(window), str(test)
        self.navigator, self.source = navigator, source


def check_block_geometry(axes: np.ndarray, where: str, source: str | None = None) -> None:
    """Raise unless the axes make a block that can detect *and* isolate one fault.

    Detection needs a parity space, ``n - 3 >= 1`` (``n >= 4`` sensors) with
    ``rank H = 3``; isolation of a fault on sensor ``j`` needs its parity
    column ``v_j`` not parallel to any other, which fails when two axes are
    collinear (``|h_i . h_j| = 1``): the two sensors are then indistinguishable
    (Sturza 1988; Potter & Suman 1977).
    """
    a = np.asarray(axes, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ConfigError(f"axes must be a list of [x, y, z] rows; got shape {a.shape}",
                          file=source, key=where)
    n = a.shape[0]
    if n < 4:
        raise ConfigError(f"a redundant block needs at least four sensors to detect a fault "
                          f"(parity space of dimension n - 3); got {n}", file=source, key=where)
    norms = np.linalg.norm(a, axis=1)
    if not np.all(np.isfinite(norms)) or np.any(norms < 1e-12):
        raise ConfigError("every axis must be a finite non-zero vector", file=source, key=where)
    u = a / norms[:, None]
    c = np.abs(u @ u.T)
    np.fill_diagonal(c, 0.0)
    i, j = np.unravel_index(int(np.argmax(c)), c.shape)
    if c[i, j] > 1.0 - 1e-9:
        raise ConfigError(f"axes of sensors {min(i, j) + 1} and {max(i, j) + 1} are collinear; "
                          "a fault on either could not be isolated", file=source, key=where)
    if np.linalg.matrix_rank(u, tol=1e-9) < 3:
        raise ConfigError("the axes are coplanar (rank H < 3): the block does not measure "
                          "all three components", file=source, key=where)


def _make_block(table: Mapping[str, Any], name: str, source: str | None) -> Any:
    from ..diagnostics.block import RedundantBlock
    key = f"{name}_block"
    if (table["preset"] is None) == (table["axes"] is None):
        raise ConfigError("give exactly one of 'preset' or 'axes'", file=source, key=key)
    try:
        if table["preset"] is not None:
            block = RedundantBlock.from_preset(table["preset"])
        else:
            axes = np.asarray(table["axes"], dtype=float)
            check_block_geometry(axes, f"{key}.axes", source)
            block = RedundantBlock(axes, table["name"])
    except ConfigError:
        raise
    except (ValueError, TypeError, KeyError) as exc:
        raise ConfigError(" ".join(str(exc).split()), file=source,
                          key=f"{key}.{'preset' if table['preset'] else 'axes'}") from None
    check_block_geometry(np.asarray(block.axes), key, source)
    return block


def load_diagnose_config(path: str | Path) -> DiagnoseConfig:
    """Load and validate the ``diagnose`` TOML (module docstring); errors name the key."""
    source = str(path)
    cfg = load_config(path, DIAGNOSE_SCHEMA)
    blocks = {n: _make_block(cfg[f"{n}_block"], n, source) for n in BLOCK_NAMES}
    sigma = {n: float(cfg[f"{n}_block"]["sigma"]) for n in BLOCK_NAMES}
    nav = NavigatorConfig.from_mapping(cfg["navigator"] or {}, source=source)
    return DiagnoseConfig(blocks, sigma, cfg["detector"]["pfa"], cfg["detector"]["window"],
                          nav, source, cfg["detector"]["test"])


def _numbered(names: Sequence[str], prefix: str) -> list[int]:
    out = []
    for c in names:
        if c.startswith(prefix) and c[len(prefix):].isdigit():
            out.append(int(c[len(prefix):]))
    return sorted(out)


def read_block_imu(path: str | Path, n_gyro: int, n_accel: int
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read a redundant-block IMU CSV (module docstring).

    Returns
    -------
    t (k,), gyro_m (k, n_gyro) [rad], accel_m (k, n_accel) [m/s]

    Raises
    ------
    InputError
        Missing or non-numeric cells (with line and column), non-increasing
        ``t``, or sensor columns that do not match the block sizes.
    """
    table = CsvTable.open(path, "t,g1,...,gN,a1,...,aM")
    table.require(["t"], what="t, g1..gN, a1..aM")
    for name, prefix, n in (("gyro", "g", n_gyro), ("accel", "a", n_accel)):
        idx = _numbered(table.names, prefix)
        if idx != list(range(1, len(idx) + 1)):
            raise InputError(f"{name} columns must be {prefix}1..{prefix}N without gaps; found "
                             f"{', '.join(prefix + str(i) for i in idx) or 'none'}",
                             file=str(path))
        if len(idx) != n:
            raise InputError(f"{len(idx)} {name} columns ({prefix}1..{prefix}{len(idx)}) but the "
                             f"{name} block has {n} sensors", file=str(path))
    g = [f"g{i}" for i in range(1, n_gyro + 1)]
    a = [f"a{i}" for i in range(1, n_accel + 1)]
    if table.n_rows < 2:
        raise InputError(f"at least two data rows are needed; found {table.n_rows}",
                         file=str(path))
    data = table.read(["t"] + g + a)
    t = data["t"]
    check_increasing(t, table)
    return (t, np.column_stack([data[c] for c in g]), np.column_stack([data[c] for c in a]))


def write_block_imu(path: str | Path, t: np.ndarray, gyro_m: np.ndarray,
                    accel_m: np.ndarray) -> None:
    """Write ``t, g1..gN, a1..aM`` (``%.17g``, atomic) -- the format :func:`read_block_imu` reads."""
    gyro_m = np.asarray(gyro_m, dtype=float)
    accel_m = np.asarray(accel_m, dtype=float)
    cols = {"t": np.asarray(t, dtype=float)}
    cols.update({f"g{i + 1}": gyro_m[:, i] for i in range(gyro_m.shape[1])})
    cols.update({f"a{i + 1}": accel_m[:, i] for i in range(accel_m.shape[1])})
    write_csv_atomic(pd.DataFrame(cols), path,
                     comments=["redundant-block IMU: t [s], g<i> angle increments [rad], "
                               "a<i> velocity increments [m/s] over (t_prev, t]"])


def parse_inject(text: str, sizes: Mapping[str, int]) -> tuple[str, Any]:
    """Parse ``block:sensor:kind:t0:magnitude[:t1]`` into ``(block, Fault)``.

    ``sensor`` is 1-based (the column number); the :class:`Fault` gets the
    0-based index.
    """
    from ..diagnostics.faults import Fault
    where = f"--inject {text!r}"
    parts = [p.strip() for p in text.split(":")]
    if len(parts) not in (5, 6):
        raise InputError("expected block:sensor:kind:t0:magnitude[:t1], e.g. "
                         "gyro:2:bias:300:4.8e-6", file=where)
    block, sensor, kind = parts[0].lower(), parts[1], parts[2].lower()
    if block not in sizes:
        raise InputError(f"block must be one of {', '.join(sizes)}; got {parts[0]!r}",
                         file=where)
    if not sensor.isdigit() or not 1 <= int(sensor) <= sizes[block]:
        raise InputError(f"sensor must be 1..{sizes[block]} (column number of the {block} "
                         f"block); got {sensor!r}", file=where)
    if kind not in _FAULT_KINDS:
        raise InputError(f"kind must be one of {', '.join(_FAULT_KINDS)}; got {parts[2]!r}",
                         file=where)
    try:
        nums = [float(p) for p in parts[3:]]
    except ValueError:
        raise InputError("t0, magnitude and t1 must be numbers", file=where) from None
    if not all(np.isfinite(nums)):
        raise InputError("t0, magnitude and t1 must be finite", file=where)
    t1 = nums[2] if len(nums) == 3 else None
    return block, Fault(kind=kind, sensor=int(sensor) - 1, t0=nums[0], magnitude=nums[1],
                        t1=t1)


def make_detector(kind: str, block: Any, cfg: DiagnoseConfig, name: str,
                  model: str | Path | None = None) -> Any:
    """A ``parity`` detector from the configuration, or a ``learned`` one from ``model``.

    The learned detector (:mod:`strapdown.diagnostics.learned`) is imported
    lazily so that the parity path needs no learning dependencies.
    """
    if kind == "parity":
        if model is not None:
            raise InputError("--model applies to --detector learned only", file="--model")
        from ..diagnostics.parity import ParityDetector
        return ParityDetector(block, cfg.sigma[name], pfa=cfg.pfa, window=cfg.window,
                              test=cfg.test)
    if kind == "learned":
        if model is None:
            raise InputError("--detector learned needs --model FILE (a trained detector)",
                             file="--model")
        try:
            from ..diagnostics.learned import LearnedDetector
        except ImportError as exc:
            raise InputError(f"the learned detector is not available ({exc}); use "
                             "--detector parity", file="--detector") from None
        try:
            return LearnedDetector.load(model, block)
        except ImportError as exc:
            raise InputError(f"the learned detector is not available ({exc}); use "
                             "--detector parity", file="--detector") from None
        except FileNotFoundError:
            raise InputError("model file not found", file=str(model)) from None
        except InputError:
            raise
        except (ValueError, KeyError, TypeError, EOFError, pickle.UnpicklingError,
                json.JSONDecodeError) as exc:
            raise InputError(f"cannot use this model for the {block.n}-sensor {name} block: "
                             f"{' '.join(str(exc).split())}", file=str(model)) from None
    raise InputError(f"detector must be parity or learned; got {kind!r}", file="--detector")


def make_detectors(kind: str, blocks: Mapping[str, Any], cfg: DiagnoseConfig,
                   model: str | Path | None = None) -> tuple[dict[str, Any], dict[str, str]]:
    """Detectors of both blocks; returns ``(detectors, kind per block)``.

    A learned model is trained for one block geometry: it is used for every
    block it matches, the other block falls back to the parity detector; a
    model that matches no block is an error (a model file of a different block).
    """
    if kind != "learned":
        return ({n: make_detector(kind, b, cfg, n, model) for n, b in blocks.items()},
                {n: kind for n in blocks})
    dets: dict[str, Any] = {}
    kinds: dict[str, str] = {}
    errors: list[InputError] = []
    for n, b in blocks.items():
        try:
            dets[n], kinds[n] = make_detector("learned", b, cfg, n, model), "learned"
        except InputError as exc:
            if "cannot use this model" not in exc.message:
                raise  # missing file, missing module: not a geometry mismatch
            errors.append(exc)
    if not dets:
        raise errors[0]
    for n, b in blocks.items():
        if n not in dets:
            dets[n], kinds[n] = make_detector("parity", b, cfg, n), "parity"
    return dets, kinds


def run_diagnose(imu_path: str | Path, config_path: str | Path, detector: str = "parity",
                 model: str | Path | None = None, inject: Sequence[str] = (),
                 init: str | None = None, out: str | Path | None = None,
                 switchover: bool = True, seed: int = 0) -> dict[str, Any]:
    """Detect, isolate and (with ``init``/``out``) navigate with switch-over.

    Parameters
    ----------
    imu_path
        Redundant-block IMU CSV (module docstring).
    config_path
        TOML with ``[gyro_block]``, ``[accel_block]``, ``[detector]``
        (optional ``[navigator]``).
    detector
        ``"parity"`` or ``"learned"`` (needs ``model``; the learned model is
        used for the block it was trained for -- it must match each block).
    inject
        Fault specifications (:func:`parse_inject`) added to the data first.
    init, out
        Initial ``lat,lon,alt,VN,VE,VD,roll,pitch,heading`` and the output
        trajectory CSV; both or neither.
    switchover
        Exclude isolated sensors before navigating.
    seed
        Seed of the generator used by random faults (noise, spikes).

    Returns
    -------
    dict
        ``blocks`` (per block: sensors, first alarm time, isolated sensor
        (1-based, None if none), alarms count), ``events`` (exclusion table
        rows, sensors 1-based), and with ``out`` the trajectory summary.
    """
    from ..diagnostics.faults import inject as inject_faults
    from ..diagnostics.switchover import exclusion_events, navigate_redundant
    if (init is None) != (out is None):
        raise InputError("--init and --out go together (navigation with switch-over)",
                         file="--init" if init is None else "--out")
    # before any work: not a folder, its folder exists, a .csv, not one of the inputs
    check_output_path(out, "--out", suffixes=(".csv",), what="trajectory CSV",
                      inputs=[imu_path, config_path, model])
    pva = parse_init(init) if init is not None else None
    cfg = load_diagnose_config(config_path)
    blocks = cfg.blocks
    sizes = {n: b.n for n, b in blocks.items()}
    faults = {n: [] for n in BLOCK_NAMES}
    for spec in inject:
        name, fault = parse_inject(spec, sizes)
        faults[name].append(fault)
    t, gm, am = read_block_imu(imu_path, sizes["gyro"], sizes["accel"])
    rng = np.random.default_rng(seed)
    meas = {"gyro": gm, "accel": am}
    for name in BLOCK_NAMES:
        if faults[name]:
            meas[name] = np.asarray(inject_faults(t, meas[name], faults[name], rng), dtype=float)
    dets, kinds = make_detectors(detector, blocks, cfg, model)
    summary: dict[str, Any] = {"imu": str(imu_path), "config": str(config_path),
                               "detector": detector, "samples": int(len(t)),
                               "t0": float(t[0]), "t1": float(t[-1]),
                               "switchover": bool(switchover),
                               "injected": list(inject),
                               "detectors": kinds}
    if pva is not None:
        res = navigate_redundant(t, meas["gyro"], meas["accel"], blocks["gyro"],
                                 blocks["accel"], pva, dets["gyro"], dets["accel"],
                                 cfg.navigator, switchover=switchover)
        traj = res.trajectory
        if not np.all(np.isfinite(traj.to_numpy())):
            raise InputError("navigation diverged (non-finite state)", file=str(imu_path))
        write_trajectory(traj, out)
        events = res.exclusions
        results = {"gyro": res.detection_gyro, "accel": res.detection_accel}
        last = traj.iloc[-1]
        summary["out"] = str(out)
        summary["rows"] = int(len(traj))
        summary["final"] = {c: float(last[c]) for c in ("lat", "lon", "alt", "VN", "VE", "VD",
                                                        "roll", "pitch", "heading")}
    else:
        results, rows = {}, []
        for name in BLOCK_NAMES:
            r = dets[name].run(t, meas[name])
            results[name] = r
            healthy = (dets[name].exclude_and_reconfigure(t, meas[name], r)[1]
                       if switchover and hasattr(dets[name], "exclude_and_reconfigure")
                       else np.ones((len(t), sizes[name]), dtype=bool))
            rows += exclusion_events(t, np.asarray(healthy, dtype=bool), name, r)
        events = pd.DataFrame(rows, columns=["t", "block", "sensor", "event"])
        if len(events):
            events = events.sort_values(["t", "block", "sensor"], kind="stable")
    summary["blocks"] = {n: _block_summary(blocks[n], results[n]) for n in BLOCK_NAMES}
    summary["events"] = [{"t": float(r.t), "block": r.block,
                          "sensor": None if r.sensor < 0 else int(r.sensor) + 1,
                          "event": r.event} for r in events.itertuples()]
    return summary


def _block_summary(block: Any, result: Any) -> dict[str, Any]:
    t_alarm = getattr(result, "first_alarm_time", None)
    iso = getattr(result, "first_isolated_sensor", None)
    alarm = np.asarray(getattr(result, "alarm", []), dtype=bool)
    return {"sensors": int(block.n),
            "first_alarm_time": (None if t_alarm is None or not np.isfinite(t_alarm)
                                 else float(t_alarm)),
            "isolated_sensor": None if iso is None or iso < 0 else int(iso) + 1,
            "alarms": int(alarm.sum())}
