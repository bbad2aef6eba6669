"""Initial alignment of a strapdown INS (thesis 2.4 and the end of 3.4; SPEC section 3).

:mod:`~strapdown.alignment.analytic`
    Analytic (coarse) alignment on a stationary base: levelling from the
    accelerometers, heading by gyrocompassing (thesis eq. 2.32-2.37; TRIAD or
    Wahba/SVD).
:mod:`~strapdown.alignment.imu_input`
    The IMU input of an alignment: increments, their means over an interval,
    levelling from the mean force, the Earth-rate check.
:mod:`~strapdown.alignment.stationarity`
    Stationarity checks of an alignment interval and their limits.
:mod:`~strapdown.alignment.error_model`
    The analytic error model (eq. 2.38) and the standard deviations of the angles.
:mod:`~strapdown.alignment.fig_2_14`
    The data and plot of thesis Fig. 2.14.
:mod:`~strapdown.alignment.fine`
    Fine alignment by a Kalman filter on zero velocity and zero displacement;
    the two-position variant that makes the horizontal gyro biases observable.
:mod:`~strapdown.alignment.transfer`
    Transfer alignment of a MEMS INS from a base INS on the same moving
    vehicle (position/velocity and optional attitude matching; lever arm and
    mounting misalignment estimated); its configuration and result types are in
    :mod:`~strapdown.alignment.transfer_config`, its health report in
    :mod:`~strapdown.alignment.transfer_health`, and the increments of an IMU offset
    from the base in :mod:`~strapdown.alignment.offset_imu`.
:mod:`~strapdown.alignment.inmotion`
    In-motion alignment from the GNSS track for vehicles that never stop.
:mod:`~strapdown.alignment.auto`
    Automatic initialisation from the IMU and GNSS of a run (static or in-motion,
    heading by gyrocompass, GNSS track or velocity matching): what ``strapdown
    navigate`` does when ``--init`` is omitted or partial.
"""
from strapdown.alignment.analytic import AlignmentResult, analytic_alignment
from strapdown.alignment.error_model import alignment_errors, alignment_sigma
from strapdown.alignment.fig_2_14 import fig_2_14_data, plot_fig_2_14
from strapdown.alignment.stationarity import check_stationary
from strapdown.alignment.fine import fine_alignment, gyrocompass_sigma, two_position_increments
from strapdown.alignment.inmotion import InMotionConfig, InMotionResult, inmotion_align
from strapdown.alignment.transfer import transfer_align
from strapdown.alignment.transfer_config import TransferConfig, TransferResult
from strapdown.alignment.auto import AutoInit, AutoInitOptions, auto_initialize

__all__ = ["AlignmentResult", "alignment_errors", "alignment_sigma", "analytic_alignment",
           "check_stationary", "fig_2_14_data", "plot_fig_2_14", "fine_alignment",
           "gyrocompass_sigma", "two_position_increments", "InMotionConfig", "InMotionResult",
           "inmotion_align", "TransferConfig", "TransferResult", "transfer_align", "AutoInit",
           "AutoInitOptions", "auto_initialize"]
