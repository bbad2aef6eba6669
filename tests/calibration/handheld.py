"""Simulated hand-held multi-position session (exact truth, vectorised).

Attitude (``C = C_nb``, body to NED)::

    C(t) = A(t) E(t),   A = C_k exp(s(tau) [phi_k]x) during move k -> k+1,
                        E = exp([eps(t)]x)  (hand tremor, zero in the initial interval)
    w_b  = E^T s'(tau) phi_k + J_r(eps) eps'           (exact)
    f_b  = C^T f_n,  f_n = (0, 0, -g)                 (kinematic acceleration ignored)
    u_a  = K_a f_b + b_a + n_a,   u_g = K_g w_b + b_g + n_g

``s`` is the quintic smoothstep (rates continuous), ``phi_k = log(C_k^T C_{k+1})``
so the axis is fixed in body axes during each move.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

G = 9.80665
DEG = np.pi / 180


def skew(v):
    v = np.asarray(v, float)
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1),
                     np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def expm_so3(v):
    v = np.asarray(v, float)
    th = np.linalg.norm(v, axis=-1)[..., None, None]
    S = skew(v)
    small = th < 1e-8
    ths = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th ** 2 / 6, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th ** 2 / 24, (1 - np.cos(ths)) / ths ** 2)
    return np.eye(3) + a * S + b * (S @ S)


def right_jacobian(v):
    th = np.linalg.norm(v, axis=-1)[..., None, None]
    S = skew(v)
    small = th < 1e-6
    ths = np.where(small, 1.0, th)
    a = np.where(small, 0.5, (1 - np.cos(ths)) / ths ** 2)
    b = np.where(small, 1.0 / 6, (ths - np.sin(ths)) / ths ** 3)
    return np.eye(3) - a * S + b * (S @ S)


def smooth(x):
    x = np.clip(x, 0, 1)
    return x ** 3 * (10 - 15 * x + 6 * x ** 2), 30 * x ** 2 * (1 - x) ** 2


@dataclass
class Session:
    t: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray
    f_true: np.ndarray          # (n, 3) true specific force, body
    w_true: np.ndarray          # (n, 3) true rate, body
    poses: list                 # true static (t0, t1) incl. the initial interval
    K_a: np.ndarray
    b_a: np.ndarray
    K_g: np.ndarray
    b_g: np.ndarray
    sigma_a: float              # per-sample accel noise [m/s^2]
    sigma_g: float              # per-sample gyro noise [rad/s]
    info: dict = field(default_factory=dict)


def random_triad(rng, scale, mis, bias):
    K = np.eye(3) + np.diag(rng.uniform(-1, 1, 3) * scale)
    K += (rng.uniform(-1, 1, (3, 3)) * mis) * (1 - np.eye(3))
    return K, rng.uniform(-1, 1, 3) * bias


def simulate(seed=0, n_poses=16, fs=100.0, t_init=30.0, t_pose=(3.0, 5.0),
             t_move=(2.0, 3.0), tremor=3e-4, accel_density=150e-6 * G,
             gyro_density=0.01 * DEG, coplanar=False, outlier=None, params_seed=None,
             earth=None):
    """Hand-held session: ``n_poses`` random poses after the initial one.

    ``outlier = (pose index >= 1, disturbance vector [m/s^2])`` is added to the accel
    output during that pose. ``params_seed``: fixed sensor errors across noise seeds.
    ``earth = (lat [rad], Omega)`` adds the Earth rate (heading north).
    """
    rng = np.random.default_rng(seed)
    prng = rng if params_seed is None else np.random.default_rng(params_seed)
    K_a, b_a = random_triad(prng, 0.02, 0.01, 0.3)
    K_g, b_g = random_triad(prng, 0.02, 0.01, 1.0 * DEG)
    m = n_poses + 1
    if coplanar:                    # rotations about the horizontal north axis only
        ang = rng.uniform(-np.pi, np.pi, m)
        ang[0] = 0.0
        rots = Rotation.from_rotvec(np.c_[ang, np.zeros(m), np.zeros(m)])
    else:
        rots = Rotation.random(m, random_state=rng.integers(1 << 31))
    C = rots.as_matrix()
    C[0] = np.eye(3)
    # timeline: init static, then (move, pose) * n_poses
    dur_p = rng.uniform(*t_pose, n_poses)
    dur_m = rng.uniform(*t_move, n_poses)
    starts_m = t_init + np.r_[0, np.cumsum(dur_m + dur_p)[:-1]]
    ends_m = starts_m + dur_m
    T = ends_m[-1] + dur_p[-1]
    t = np.arange(0, T, 1 / fs)
    n = t.size
    poses = [(0.0, t_init)] + [(a, a + d) for a, d in zip(ends_m, dur_p)]
    # pose index of the last pose reached at t, and move progress
    k = np.searchsorted(starts_m, t, side="right")        # 0 before first move
    phi = np.zeros((m, 3))
    for j in range(n_poses):
        phi[j] = Rotation.from_matrix(C[j].T @ C[j + 1]).as_rotvec()
    prev = np.maximum(k - 1, 0)                            # move index in progress / done
    tau = np.where(k > 0, (t - starts_m[prev]) / dur_m[prev], 0.0)
    s, ds = smooth(tau)
    moving = (k > 0) & (tau < 1)
    ds = np.where(moving, ds / dur_m[prev], 0.0)
    base = np.where(k[:, None, None] > 0, C[prev], C[0])
    s = np.where(k > 0, s, 0.0)
    A = base @ expm_so3(s[:, None] * phi[prev] * (k[:, None] > 0))
    wA = ds[:, None] * phi[prev] * (k[:, None] > 0)
    # tremor: sum of sinusoids, ramped in after the initial interval
    ramp, dramp = smooth((t - t_init + 1.0) / 1.0)
    freqs = rng.uniform(3, 9, (3, 3))
    phase = rng.uniform(0, 2 * np.pi, (3, 3))
    arg = 2 * np.pi * freqs[None] * t[:, None, None] + phase[None]
    amp = tremor / np.sqrt(1.5)
    sn = amp * np.sin(arg).sum(-1)
    dsn = amp * (2 * np.pi * freqs[None] * np.cos(arg)).sum(-1)
    eps = ramp[:, None] * sn
    deps = dramp[:, None] * sn + ramp[:, None] * dsn
    E = expm_so3(eps)
    Cnb = A @ E
    w = np.einsum("nji,nj->ni", E, wA) + np.einsum("nij,nj->ni", right_jacobian(eps), deps)
    f_n = np.array([0.0, 0.0, -G])
    f = np.einsum("nji,j->ni", Cnb, f_n)
    if earth is not None:
        lat, om = earth
        w = w + np.einsum("nji,j->ni", Cnb, om * np.array([np.cos(lat), 0, -np.sin(lat)]))
    sa, sg = accel_density * np.sqrt(fs), gyro_density * np.sqrt(fs)
    ua = f @ K_a.T + b_a + sa * rng.standard_normal((n, 3))
    ug = w @ K_g.T + b_g + sg * rng.standard_normal((n, 3))
    if outlier is not None:
        j, d = outlier
        a, e = poses[j]
        ua[(t >= a) & (t <= e)] += np.asarray(d, float)
    return Session(t, ug, ua, f, w, poses, K_a, b_a, K_g, b_g, sa, sg)
