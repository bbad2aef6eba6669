"""Geometry of a redundant block of single-axis inertial sensors (SPEC section 8).

A redundant block has ``n >= 4`` single-axis sensors (gyros or accelerometers)
whose unit sensitive axes ``h_i`` are fixed in the body frame ``b`` (FRD). The
measurement model is linear in the body-frame quantity ``x`` (angular rate
[rad/s] or specific force [m/s²]):

.. math::

    m = H x + e, \\qquad H = \\begin{bmatrix} h_1^T \\\\ \\vdots \\\\ h_n^T \\end{bmatrix}
    \\in \\mathbb{R}^{n\\times 3}, \\qquad e \\sim N(0, \\operatorname{diag}\\sigma^2).

With ``rank H = 3`` the left null space of ``H`` has dimension ``n - 3``; a
basis ``V`` with ``V H = 0`` and ``V V^T = I`` gives the *parity vector*

.. math::

    p = V m = V e,

which does not depend on the (unknown) motion ``x`` and is therefore the basis
of fault detection and isolation (see :mod:`strapdown.diagnostics.parity`).

References
----------
.. [1] J. E. Potter and M. C. Suman, "Thresholdless redundancy management with
   arrays of skewed instruments", AGARDograph AG-224, Integrity in Electronic
   Flight Control Systems, 1977, pp. 15-1 to 15-25.
.. [2] M. A. Sturza, "Navigation system integrity monitoring using redundant
   measurements", Navigation (J. Inst. Navigation) 35(4), 1988, pp. 483-501.
.. [3] F. Gustafsson, *Adaptive Filtering and Change Detection*, Wiley 2000,
   ch. 11 "Change detection based on algebraical consistency tests" (parity
   space).
"""
from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from strapdown.config import ConfigError, Spec, validate
from strapdown.config.files import locate, read_toml

__all__ = ["RedundantBlock", "load_block", "PRESETS", "BLOCK_SCHEMA"]

#: Two axes count as collinear when ``|cos(angle)| > 1 - COLLINEAR_TOL``.
COLLINEAR_TOL = 1e-9

#: The "magic" angle ``arctan(sqrt(2)) = 54.7356°`` between a cube diagonal and a cube edge.
_MAGIC = math.atan(math.sqrt(2.0))


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _preset_triad_skew() -> np.ndarray:
    # Orthogonal triad plus one skewed sensor along the cube diagonal: the cheapest
    # block with a parity space (n - 3 = 1): faults are detectable, not isolable.
    return np.vstack([np.eye(3), np.ones(3) / math.sqrt(3.0)])


def _preset_cone6() -> np.ndarray:
    # Six axes on a cone of half-angle arctan(sqrt 2) = 54.7356 deg about z, azimuths
    # 0, 60, ..., 300 deg. At this half-angle and equally spaced azimuths H^T H = (n/3) I,
    # the isotropic (minimum-GDOP) geometry of Sturza [2] -- the same H^T H = 2 I as the
    # dodecahedron (face-normal) configuration.
    az = np.deg2rad(np.arange(6) * 60.0)
    s, c = math.sin(_MAGIC), math.cos(_MAGIC)
    return np.column_stack([s * np.cos(az), s * np.sin(az), np.full(6, c)])


def _preset_two_triads() -> np.ndarray:
    # Two orthogonal triads; the second is the first rotated by 45 deg about z and then
    # by arctan(1/sqrt 2) = 35.26 deg about x (b-frame axes: axes2 = Rx Rz e_i), so no
    # axis of the second triad is collinear with one of the first.
    rot = _rot_x(math.atan(1.0 / math.sqrt(2.0))) @ _rot_z(math.radians(45.0))
    return np.vstack([np.eye(3), rot.T])  # rows of rot.T = columns of rot = rot @ e_i


#: Preset name -> function returning the (n, 3) axes (rows, body frame FRD).
PRESETS = {
    "triad_skew": _preset_triad_skew,
    "cone6": _preset_cone6,
    "two_triads": _preset_two_triads,
}


def _check_axes(axes: ArrayLike) -> np.ndarray:
    """Validate and normalize sensor axes; ValueError naming the problem."""
    a = np.asarray(axes, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"sensor axes must be an (n, 3) array, got shape {a.shape}")
    n = a.shape[0]
    if n < 4:
        raise ValueError(f"fewer than four sensors: no parity space (got {n} sensor"
                         f"{'' if n == 1 else 's'}; need n >= 4)")
    if not np.all(np.isfinite(a)):
        bad = int(np.nonzero(~np.all(np.isfinite(a), axis=1))[0][0])
        raise ValueError(f"sensor {bad} axis is not finite: {a[bad].tolist()}")
    norms = np.linalg.norm(a, axis=1)
    if np.any(norms < 1e-12):
        bad = int(np.nonzero(norms < 1e-12)[0][0])
        raise ValueError(f"sensor {bad} axis is zero")
    a = a / norms[:, None]
    cos = a @ a.T
    iu = np.triu_indices(n, 1)
    coll = np.abs(cos[iu]) > 1.0 - COLLINEAR_TOL
    if np.any(coll):
        i, j = iu[0][coll][0], iu[1][coll][0]
        raise ValueError(f"sensors {i} and {j} are collinear (|cos| = {abs(cos[i, j]):.12f})")
    sv = np.linalg.svd(a, compute_uv=False)
    if sv[-1] < 1e-9 * sv[0]:
        raise ValueError("sensor axes are coplanar (rank < 3): the block cannot measure a "
                         "3-D vector")
    return a


class RedundantBlock:
    """A redundant block of ``n >= 4`` single-axis sensors with fixed axes.

    Parameters
    ----------
    axes
        ``(n, 3)`` sensitive axes in body axes (FRD), normalized here.
    name
        Label (a preset name or ``"custom"``).

    Attributes
    ----------
    n : int
        Number of sensors.
    axes, H : ndarray, shape (n, 3)
        Unit axes; the measurement matrix ``H`` (``m = H x + e``) is the same array.
    V : ndarray, shape (n - 3, n)
        Parity matrix: orthonormal basis of the left null space of ``H``,
        ``V H = 0``, ``V V^T = I``; from the full SVD ``H = U S W^T`` as the
        transposed last ``n - 3`` columns of ``U`` (Potter & Suman [1]).
    sigma_gyro, sigma_accel : float or None
        Optional white-noise σ per sample [rad/s], [m/s²] from a ``[block]``
        table (see :meth:`from_table`).

    Raises
    ------
    ValueError
        Fewer than four sensors ("no parity space"), non-finite or zero axes,
        two collinear axes (``|cos| > 1 - 1e-9``, "sensors i and j are
        collinear"), coplanar axes (rank < 3).

    Notes
    -----
    Sensor indices are 0-based everywhere.
    """

    def __init__(self, axes: ArrayLike, name: str = "custom") -> None:
        self.axes: np.ndarray = _check_axes(axes)
        self.name: str = str(name)
        self.n: int = int(self.axes.shape[0])
        self.H: np.ndarray = self.axes
        self.V: np.ndarray = _left_null_space(self.H)
        self.sigma_gyro: float | None = None
        self.sigma_accel: float | None = None

    def __repr__(self) -> str:
        return f"RedundantBlock(name={self.name!r}, n={self.n})"

    # ------------------------------------------------------------------ presets
    @classmethod
    def presets(cls) -> list[str]:
        """Names accepted by :meth:`from_preset`."""
        return list(PRESETS)

    @classmethod
    def from_preset(cls, name: str) -> RedundantBlock:
        """A preset block.

        ``"triad_skew"``
            Orthogonal triad + one sensor along ``(1, 1, 1)/sqrt(3)`` (n = 4;
            one parity equation: detection only, no isolation).
        ``"cone6"``
            Six sensors on a cone of half-angle 54.7356° (``arctan sqrt 2``)
            about z at azimuths 0, 60, ..., 300°; ``H^T H = 2 I`` (isotropic,
            the optimal-GDOP geometry of Sturza [2], same ``H^T H`` as the
            dodecahedron configuration).
        ``"two_triads"``
            Two orthogonal triads, the second one's axes ``R e_i`` with
            ``R = Rx(35.26°) Rz(45°)`` (``35.26° = arctan(1/sqrt 2)``).
        """
        try:
            make = PRESETS[name]
        except KeyError:
            raise ValueError(f"unknown block preset {name!r}; known presets: "
                             f"{', '.join(PRESETS)}") from None
        return cls(make(), name=name)

    # ------------------------------------------------------------------ algebra
    def parity(self, m: ArrayLike) -> np.ndarray:
        """Parity vectors ``p_k = V m_k``.

        Parameters
        ----------
        m
            ``(k, n)`` measurements (or one ``(n,)`` sample).

        Returns
        -------
        ndarray, shape (k, n - 3)
            Independent of ``x``: ``p = V e`` (+ ``V f`` for a fault ``f``).
        """
        mm = self._check_m(m)
        return mm @ self.V.T

    def estimate(self, m: ArrayLike, healthy: ArrayLike | None = None) -> np.ndarray:
        """Least-squares estimate ``x = H_s^+ m_s`` from the healthy sensors.

        Parameters
        ----------
        m
            ``(k, n)`` measurements.
        healthy
            ``(n,)`` bool mask of the sensors to use; ``None`` = all.

        Returns
        -------
        ndarray, shape (k, 3)

        Raises
        ------
        ValueError
            Fewer than three healthy sensors, or healthy axes of rank < 3.
        """
        mm = self._check_m(m)
        if healthy is None:
            mask = np.ones(self.n, dtype=bool)
        else:
            mask = np.asarray(healthy, dtype=bool)
            if mask.shape != (self.n,):
                raise ValueError(f"healthy mask must have shape ({self.n},), got {mask.shape}")
        hs = self.H[mask]
        if hs.shape[0] < 3:
            raise ValueError(f"only {hs.shape[0]} healthy sensor(s): at least 3 are needed "
                             "to estimate a 3-D vector")
        sv = np.linalg.svd(hs, compute_uv=False)
        if sv[-1] < 1e-9 * sv[0]:
            raise ValueError("healthy sensor axes are coplanar (rank < 3): the vector is "
                             "not observable")
        return mm[:, mask] @ np.linalg.pinv(hs).T

    def simulate(self, x_true: ArrayLike, sigma: float | ArrayLike,
                 rng: np.random.Generator | None = None) -> np.ndarray:
        """Measurements ``m = H x + e`` with white Gaussian ``e``, ``σ`` per sensor.

        Parameters
        ----------
        x_true
            ``(k, 3)`` true body-frame vector (or ``(3,)``).
        sigma
            Noise σ, a scalar or ``(n,)``, in the unit of ``x``.
        rng
            Random generator (``numpy.random.default_rng()`` if None).

        Returns
        -------
        ndarray, shape (k, n)
        """
        x = np.atleast_2d(np.asarray(x_true, dtype=float))
        if x.shape[1] != 3:
            raise ValueError(f"x_true must have shape (k, 3), got {x.shape}")
        sig = _sigma_vector(sigma, self.n)
        rng = np.random.default_rng() if rng is None else rng
        return x @ self.H.T + rng.standard_normal((x.shape[0], self.n)) * sig

    def subset(self, healthy: ArrayLike) -> RedundantBlock:
        """The block of the sensors selected by ``healthy`` (needs >= 4 of them)."""
        mask = np.asarray(healthy, dtype=bool)
        out = RedundantBlock(self.axes[mask], name=f"{self.name}[{','.join(map(str, np.nonzero(mask)[0]))}]")
        out.sigma_gyro, out.sigma_accel = self.sigma_gyro, self.sigma_accel
        return out

    def _check_m(self, m: ArrayLike) -> np.ndarray:
        mm = np.atleast_2d(np.asarray(m, dtype=float))
        if mm.shape[-1] != self.n:
            raise ValueError(f"measurements must have {self.n} columns (one per sensor), "
                             f"got shape {mm.shape}")
        return mm

    # ------------------------------------------------------------------ TOML
    def to_table(self) -> dict[str, Any]:
        """The ``[block]`` table: ``preset = NAME`` for a preset, else ``axes``.

        Noise keys ``sigma_gyro`` / ``sigma_accel`` are written (with units
        ``rad/s`` / ``m/s^2``) when set.
        """
        table: dict[str, Any]
        if self.name in PRESETS and np.allclose(_check_axes(PRESETS[self.name]()), self.axes,
                                                rtol=0.0, atol=1e-15):
            table = {"preset": self.name}
        else:
            table = {"axes": [[float(v) for v in row] for row in self.axes]}
            if self.name != "custom":
                table["name"] = self.name
        if self.sigma_gyro is not None:
            table["sigma_gyro"] = f"{float(self.sigma_gyro)!r} rad/s"
        if self.sigma_accel is not None:
            table["sigma_accel"] = f"{float(self.sigma_accel)!r} m/s**2"
        return table

    @classmethod
    def from_table(cls, table: Mapping[str, Any], source: str | None = "<config>",
                   *, prefix: str = "block") -> RedundantBlock:
        """Build a block from a ``[block]`` table.

        Keys: ``preset`` (one of :meth:`presets`) *or* ``axes`` (array of
        ``[x, y, z]`` rows, body FRD); optional ``name``, ``sigma_gyro``
        (e.g. ``"0.15 deg/s"``, white noise σ per sample) and ``sigma_accel``
        (e.g. ``"2 mg"``).

        Raises
        ------
        ConfigError
            Naming ``source`` and the dotted key (``block.axes``, ...), also for
            bad geometry.
        """
        vals = validate(table, BLOCK_SCHEMA, source, prefix=prefix)
        if (vals["preset"] is None) == (vals["axes"] is None):
            key = f"{prefix}.axes" if vals["preset"] is not None else f"{prefix}.preset"
            raise ConfigError("give exactly one of 'preset' (" + ", ".join(PRESETS)
                              + ") or 'axes' (an array of [x, y, z] rows)", file=source,
                              key=key)
        if vals["preset"] is not None:
            block = cls.from_preset(vals["preset"])
        else:
            try:
                block = cls(vals["axes"], name=vals["name"] or "custom")
            except ValueError as exc:
                raise ConfigError(str(exc), file=source, key=f"{prefix}.axes") from None
        block.sigma_gyro = vals["sigma_gyro"]
        block.sigma_accel = vals["sigma_accel"]
        return block


#: Schema of the ``[block]`` table (see :meth:`RedundantBlock.from_table`).
BLOCK_SCHEMA: dict[str, Any] = {
    "preset": Spec(type=str, default=None, choices=tuple(PRESETS),
                   doc="block geometry preset"),
    "axes": Spec(type=list, default=None, items=Spec(type=list, length=3, items=Spec(type=float)),
                 doc="sensor axes, rows [x, y, z] in body FRD"),
    "name": Spec(type=str, default=None, doc="label of a custom block"),
    "sigma_gyro": Spec(unit="rad/s", default=None, min=0.0, exclusive_min=True,
                       doc="gyro white noise sigma per sample (> 0)"),
    "sigma_accel": Spec(unit="m/s**2", default=None, min=0.0, exclusive_min=True,
                        doc="accelerometer white noise sigma per sample (> 0)"),
}


def _left_null_space(h: np.ndarray) -> np.ndarray:
    """Orthonormal ``V`` ((n-3), n) with ``V h = 0`` from the full SVD of ``h``."""
    u, _, _ = np.linalg.svd(h, full_matrices=True)
    v = u[:, h.shape[1]:].T
    # Sign convention (the basis is unique only up to an orthogonal transform): make the
    # largest entry of each row positive so that results are reproducible across LAPACKs.
    idx = np.argmax(np.abs(v), axis=1)
    v = v * np.sign(v[np.arange(v.shape[0]), idx])[:, None]
    return np.ascontiguousarray(v)


def _sigma_vector(sigma: float | ArrayLike, n: int) -> np.ndarray:
    sig = np.asarray(sigma, dtype=float)
    if sig.ndim == 0:
        sig = np.full(n, float(sig))
    if sig.shape != (n,):
        raise ValueError(f"sigma must be a scalar or have shape ({n},), got {sig.shape}")
    if not np.all(np.isfinite(sig)) or np.any(sig <= 0.0):
        raise ValueError(f"sigma must be finite and positive, got {sig.tolist()}")
    return sig


def load_block(path: str | os.PathLike) -> RedundantBlock:
    """Load the ``[block]`` table of a TOML file (other tables are ignored).

    Raises
    ------
    ConfigError
        Naming the file, the line and the key (``block``, ``block.axes`` ...).
    """
    name = os.fspath(path)
    data, text = read_toml(path)
    if "block" not in data:
        raise ConfigError("missing table [block] (preset = \"cone6\" or axes = [[x, y, z], ...])",
                          file=name, key="block")
    try:
        return RedundantBlock.from_table(data["block"], name)
    except ConfigError as exc:
        located = locate(exc, text)
        if located is exc:
            raise
        raise located from None
