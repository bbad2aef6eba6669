"""State estimation: generic linear(ized) filters and smoothers (thesis ch. 3).

:mod:`strapdown.estimation.filters` provides the Kalman filter (Joseph form),
the sequential (scalar, "compact") Kalman filter, the RTS smoother and χ² innovation
gating; :mod:`strapdown.estimation.adaptive_filters` the innovation-based adaptive
filter (thesis eq. 3.27-3.28) and the Jazwinski filter (eq. 3.34-3.37);
:mod:`strapdown.estimation.set_membership` an ellipsoidal set-membership filter.

:mod:`strapdown.estimation.error_model`: the phi-angle NED INS error model
(15/21 states, optional sensor misalignment, GNSS lever arm and latency), Van
Loan discretization, measurement matrices, closed-loop correction.
:mod:`strapdown.estimation.integration`: loosely coupled INS/GNSS integration
(GNSS position/velocity, baro, ZUPT, odometer, non-holonomic constraint; closed
or open loop; smoothing), a pipeline of named steps (:mod:`.pipeline`) over the
aids' measurement models (:mod:`.aids`) and the lock-out recovery and verdict of
:mod:`.health`. :mod:`strapdown.estimation.sensor_noise`: filter noise from a
sensor preset or model file (the Allan cover of :mod:`.sensor_noise_cover`), from a
data sheet (:mod:`.sensor_noise_datasheet`) or an Allan fit (:mod:`.sensor_noise_allan`).
:mod:`strapdown.estimation.time_offset`: GNSS-vs-IMU time offset.
:mod:`strapdown.estimation.zupt`: standstill detection.
"""

from strapdown.estimation.adaptive_filters import (
    AdaptiveKalmanFilter,
    JazwinskiFilter,
    manoeuvre_detector,
)
from strapdown.estimation.filters import (
    FilterDivergenceError,
    FilterHistory,
    KalmanFilter,
    SequentialKalmanFilter,
    UpdateRecord,
    chi2_gate_threshold,
    rts_smoother,
)
from strapdown.estimation.set_membership import SetMembershipFilter

__all__ = [
    "AdaptiveKalmanFilter",
    "FilterDivergenceError",
    "FilterHistory",
    "JazwinskiFilter",
    "KalmanFilter",
    "SequentialKalmanFilter",
    "SetMembershipFilter",
    "UpdateRecord",
    "chi2_gate_threshold",
    "manoeuvre_detector",
    "rts_smoother",
]
