"""The calibration model of a sensor triad and the calibration file.

Model (thesis 3.5, the accelerometer equation ``U = K a + U0 + n``; the same
form for the gyros, with the g-sensitive term of the second calibration stage)::

    u = K x + b (+ G f)        x = K^-1 (u - b - G f)

``u`` the sensor output [rad/s | m/s^2] (rates, or increments divided by the
sample interval), ``x`` the true input resolved in the body axes of the block,
``K`` the 3x3 sensitivity matrix: ``K = diag(1 + s) + M`` with the scale-factor
errors ``s`` and the off-diagonal misalignment / cross-coupling ``M`` (row ``i``
is the sensitive axis ``e_i(alpha_i, beta_i)`` of sensor ``i`` times its scale
factor, to first order ``M[i, (i+1)%3] = alpha_i``, ``M[i, (i+2)%3] = beta_i``
in the convention of :meth:`strapdown.imu.TriadErrors.sensitive_axes`), ``b``
the bias and ``G`` the gyro g-sensitivity [rad/s per m/s^2] acting on the
specific force ``f``.

Parameter vector (for covariances): ``K`` row by row (9), ``b`` (3), and for
gyros with g-sensitivity ``G`` row by row (9); :data:`PARAMETER_NAMES`.

Calibration file (TOML; quantities carry units, converted with pint)::

    [accel]
    matrix = [[1.0003, 2.1e-4, -1.0e-4], [...], [...]]     # K, dimensionless
    bias = ["1.2 mg", "-0.4 mg", "0.9 mg"]
    matrix_sigma = [[2e-5, 1e-5, 1e-5], [...], [...]]       # optional
    bias_sigma = ["0.01 mg", "0.01 mg", "0.01 mg"]          # optional
    [gyro]
    matrix = [[...], [...], [...]]
    bias = ["0.5 deg/h", "-0.2 deg/h", "0.1 deg/h"]
    g_sensitivity = [["0.01 deg/h/g", ...], [...], [...]]   # optional
    [info]                                                  # optional, free text
    source = "strapdown calibrate session ..."

Unknown tables or keys are errors naming the key (:mod:`strapdown.config`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..config import ConfigError
from ..config.files import read_toml, toml_value
from ..config.units import parse_quantity
from ..io.atomic import atomic_path

__all__ = ["TriadCalibration", "ImuCalibration", "PARAMETER_NAMES", "load_calibration",
           "save_calibration"]

_AX = "xyz"
#: Names of the parameter vector of :attr:`TriadCalibration.covariance`.
PARAMETER_NAMES = ([f"K_{a}{b}" for a in _AX for b in _AX] + [f"b_{a}" for a in _AX]
                   + [f"G_{a}{b}" for a in _AX for b in _AX])
_UNITS = {"gyro": "rad/s", "accel": "m/s**2"}
_G_UNIT = "rad/s/(m/s**2)"


@dataclass
class TriadCalibration:
    """Calibration of one sensor triad (module notes: ``u = K x + b (+ G f)``).

    Attributes
    ----------
    kind
        ``"gyro"`` or ``"accel"``.
    matrix
        ``K`` (3, 3), dimensionless.
    bias
        ``b`` (3,) [rad/s | m/s^2].
    g_sensitivity
        ``G`` (3, 3) [rad/s per m/s^2] (gyros only) or None.
    covariance
        Covariance of the estimated parameters (order :data:`PARAMETER_NAMES`,
        the first 12 or all 21), or None.
    info
        Free-form provenance (method, residual RMS, segments used ...).
    """

    kind: str
    matrix: NDArray = field(default_factory=lambda: np.eye(3))
    bias: NDArray = field(default_factory=lambda: np.zeros(3))
    g_sensitivity: NDArray | None = None
    covariance: NDArray | None = None
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in _UNITS:
            raise ValueError(f"kind must be 'gyro' or 'accel', got {self.kind!r}")
        self.matrix = np.asarray(self.matrix, dtype=float).reshape(3, 3)
        self.bias = np.asarray(self.bias, dtype=float).reshape(3)
        if self.g_sensitivity is not None:
            if self.kind != "gyro":
                raise ValueError("g_sensitivity is a gyro term")
            self.g_sensitivity = np.asarray(self.g_sensitivity, dtype=float).reshape(3, 3)
        if not (np.all(np.isfinite(self.matrix)) and np.all(np.isfinite(self.bias))):
            raise ValueError("calibration matrix and bias must be finite")
        if abs(np.linalg.det(self.matrix)) < 1e-6:
            raise ValueError("calibration matrix is singular")
        if self.covariance is not None:
            c = np.asarray(self.covariance, dtype=float)
            if c.shape not in ((12, 12), (21, 21)):
                raise ValueError("covariance must be (12, 12) or (21, 21) (PARAMETER_NAMES)")
            self.covariance = c

    # -- derived quantities -----------------------------------------------------------
    @property
    def scale_factor(self) -> NDArray:
        """Scale-factor errors ``s = diag(K) - 1``."""
        return np.diagonal(self.matrix) - 1.0

    @property
    def misalignment(self) -> NDArray:
        """Off-diagonal part ``M`` of ``K`` (small angles [rad] / couplings)."""
        return self.matrix - np.diag(np.diagonal(self.matrix))

    @property
    def sigma(self) -> dict[str, float]:
        """1σ of each estimated parameter (:data:`PARAMETER_NAMES`), empty without covariance."""
        if self.covariance is None:
            return {}
        sd = np.sqrt(np.clip(np.diagonal(self.covariance), 0, None))
        return {k: float(v) for k, v in zip(PARAMETER_NAMES, sd)}

    # -- use --------------------------------------------------------------------------
    def correct(self, u: ArrayLike, f: ArrayLike | None = None) -> NDArray:
        """True input ``x = K^-1 (u - b - G f)`` from outputs ``u`` (m, 3); ``f`` (m, 3) the
        (corrected) specific force for the gyro g-sensitive term."""
        u = np.asarray(u, dtype=float)
        r = u - self.bias
        if self.g_sensitivity is not None and f is not None:
            r = r - np.asarray(f, dtype=float) @ self.g_sensitivity.T
        return np.linalg.solve(self.matrix, r.reshape(-1, 3).T).T.reshape(u.shape)

    def apply(self, x: ArrayLike, f: ArrayLike | None = None) -> NDArray:
        """The forward model ``u = K x + b (+ G f)`` (stand simulation, tests)."""
        x = np.asarray(x, dtype=float)
        u = x.reshape(-1, 3) @ self.matrix.T + self.bias
        if self.g_sensitivity is not None and f is not None:
            u = u + np.asarray(f, dtype=float).reshape(-1, 3) @ self.g_sensitivity.T
        return u.reshape(x.shape)

    def correct_increments(self, d: ArrayLike, dt: ArrayLike, dv: ArrayLike | None = None
                           ) -> NDArray:
        """:meth:`correct` for increments ``d`` (m, 3) over intervals ``dt`` (m,): the bias
        enters as ``b dt``, the g-sensitive term as ``G dv`` (``dv`` the corrected velocity
        increments)."""
        d = np.asarray(d, dtype=float).reshape(-1, 3)
        dt = np.asarray(dt, dtype=float).reshape(-1, 1)
        r = d - self.bias * dt
        if self.g_sensitivity is not None and dv is not None:
            r = r - np.asarray(dv, dtype=float).reshape(-1, 3) @ self.g_sensitivity.T
        return np.linalg.solve(self.matrix, r.T).T

    # -- file -------------------------------------------------------------------------
    def to_table(self) -> dict[str, Any]:
        """TOML table (module notes), SI units written explicitly."""
        unit = _UNITS[self.kind]
        t: dict[str, Any] = {"matrix": self.matrix.tolist(),
                             "bias": [f"{float(v)!r} {unit}" for v in self.bias]}
        if self.g_sensitivity is not None:
            t["g_sensitivity"] = [[f"{float(v)!r} {_G_UNIT}" for v in row]
                                  for row in self.g_sensitivity]
        sig = self.sigma
        if sig:
            t["matrix_sigma"] = [[float(sig[f"K_{a}{b}"]) for b in _AX] for a in _AX]
            t["bias_sigma"] = [f"{float(sig[f'b_{a}'])!r} {unit}" for a in _AX]
            if self.g_sensitivity is not None and "G_xx" in sig:
                t["g_sensitivity_sigma"] = [[f"{float(sig[f'G_{a}{b}'])!r} {_G_UNIT}" for b in _AX]
                                            for a in _AX]
        return t

    @classmethod
    def from_table(cls, kind: str, table: dict[str, Any], source: str | None = None
                   ) -> TriadCalibration:
        """Inverse of :meth:`to_table`; quantities with units (catalogue units allowed)."""
        allowed = {"matrix", "bias", "g_sensitivity", "matrix_sigma", "bias_sigma",
                   "g_sensitivity_sigma"}
        for key in table:
            if key not in allowed:
                raise ConfigError(f"unknown key; expected one of {', '.join(sorted(allowed))}",
                                  file=source, key=f"{kind}.{key}")
        unit = _UNITS[kind]

        def mat(key: str, target: str | None) -> NDArray:
            v = table[key]
            if not (isinstance(v, list) and len(v) == 3
                    and all(isinstance(r, list) and len(r) == 3 for r in v)):
                raise ConfigError("expected a 3x3 array", file=source, key=f"{kind}.{key}")
            return np.array([[parse_quantity(x, target or "", key=f"{kind}.{key}",
                                             source=source) for x in r] for r in v])

        def vec(key: str) -> NDArray:
            v = table[key]
            if not (isinstance(v, list) and len(v) == 3):
                raise ConfigError("expected 3 values", file=source, key=f"{kind}.{key}")
            return np.array([parse_quantity(x, unit, key=f"{kind}.{key}", source=source)
                             for x in v])

        if "matrix" not in table or "bias" not in table:
            raise ConfigError("needs 'matrix' and 'bias'", file=source, key=kind)
        K = mat("matrix", None)
        b = vec("bias")
        G = mat("g_sensitivity", _G_UNIT) if "g_sensitivity" in table else None
        cov = None
        if "matrix_sigma" in table and "bias_sigma" in table:
            s = np.r_[mat("matrix_sigma", None).ravel(), vec("bias_sigma")]
            if G is not None and "g_sensitivity_sigma" in table:
                s = np.r_[s, mat("g_sensitivity_sigma", _G_UNIT).ravel()]
            cov = np.diag(s ** 2)
        try:
            return cls(kind, K, b, G, cov)
        except ValueError as exc:
            raise ConfigError(str(exc), file=source, key=kind) from None


@dataclass
class ImuCalibration:
    """Gyro and accelerometer calibrations of one IMU (either may be None)."""

    gyro: TriadCalibration | None = None
    accel: TriadCalibration | None = None
    info: dict = field(default_factory=dict)

    def correct_rates(self, gyro: ArrayLike, accel: ArrayLike) -> tuple[NDArray, NDArray]:
        """Corrected rates and specific force (m, 3) each (accelerometers first: the gyro
        g-sensitive term uses the corrected force)."""
        a = np.asarray(accel, float) if self.accel is None else self.accel.correct(accel)
        g = np.asarray(gyro, float) if self.gyro is None else self.gyro.correct(gyro, a)
        return g, a

    def correct_increments(self, t: ArrayLike, dtheta: ArrayLike, dv: ArrayLike
                           ) -> tuple[NDArray, NDArray]:
        """Corrected increments over ``(t_{k-1}, t_k]`` (row 0, the initial time, unchanged)."""
        t = np.asarray(t, dtype=float)
        dt = np.r_[0.0, np.diff(t)]
        a = np.asarray(dv, float).copy() if self.accel is None else \
            self.accel.correct_increments(dv, dt)
        g = np.asarray(dtheta, float).copy() if self.gyro is None else \
            self.gyro.correct_increments(dtheta, dt, a)
        a[0], g[0] = np.asarray(dv, float)[0], np.asarray(dtheta, float)[0]
        return g, a


def save_calibration(cal: ImuCalibration, path: str | Path) -> Path:
    """Write a calibration TOML file (module notes); returns the path."""
    lines = []

    def emit(name: str, table: dict[str, Any]) -> None:
        lines.append(f"[{name}]")
        for k, v in table.items():
            lines.append(f"{k} = {toml_value(v, finite=True)}")
        lines.append("")

    if cal.info:
        emit("info", {k: str(v) for k, v in cal.info.items()})
    for name in ("gyro", "accel"):
        tr = getattr(cal, name)
        if tr is not None:
            emit(name, tr.to_table())
    p = Path(path)
    with atomic_path(p) as tmp:     # an OSError names ``path``, never the temporary file
        tmp.write_text("\n".join(lines), encoding="utf-8")
    return p


def load_calibration(path: str | Path) -> ImuCalibration:
    """Read a calibration TOML file (module notes); errors name the file and key."""
    src = str(path)
    doc, _ = read_toml(path)        # missing, unreadable, not UTF-8, bad TOML: names the file
    for key in doc:
        if key not in ("gyro", "accel", "info"):
            raise ConfigError("unknown table; expected [gyro], [accel], [info]", file=src,
                              key=key)
    if "gyro" not in doc and "accel" not in doc:
        raise ConfigError("needs a [gyro] or an [accel] table", file=src)
    return ImuCalibration(
        TriadCalibration.from_table("gyro", doc["gyro"], src) if "gyro" in doc else None,
        TriadCalibration.from_table("accel", doc["accel"], src) if "accel" in doc else None,
        dict(doc.get("info", {})))


