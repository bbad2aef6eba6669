"""Calibration of the sensor block (thesis 3.5 and conclusions; SPEC section 7).

:mod:`~strapdown.calibration.model`
    The triad model ``u = K x + b (+ G f)``, :class:`TriadCalibration`,
    :class:`ImuCalibration` and the calibration TOML file.
:mod:`~strapdown.calibration.stand`
    Dividing-head position sequences (6, 12, 18, 24, single-axis re-mounting),
    rate-table programmes and simulated stand outputs.
:mod:`~strapdown.calibration.accel`
    Accelerometer triad: pairs of opposite positions, least squares over
    known orientations, the norm method for unknown orientations; covariances
    and residual outlier flags.
:mod:`~strapdown.calibration.gyro`
    Gyro triad: rate table (scale factors and cross-coupling), biases and
    g-sensitivity from static positions, full rotations (Ferraris).
:mod:`~strapdown.calibration.session_segments`
    Segment files (the imucal format and a generic one) and their validation
    against the data.
:mod:`~strapdown.calibration.session_input`
    The IMU input of a calibration: the imucal session CSV (continuous or
    annotated with part labels), other IMU files, declared units of raw data.
:mod:`~strapdown.calibration.session`
    A whole static + rotation (or rate-table) session.
:mod:`~strapdown.calibration.reference`
    Calibration of a used SINS against a reference SINS on the same moving
    vehicle, and the effect of the reference's own errors.
"""
from strapdown.calibration.accel import calibrate_accel, local_gravity
from strapdown.calibration.gyro import (calibrate_gyro_rate_table, calibrate_gyro_rotations,
                                        gyro_bias_g_sensitivity)
from strapdown.calibration.model import (PARAMETER_NAMES, ImuCalibration, TriadCalibration,
                                         load_calibration, save_calibration)
from strapdown.calibration.reference import (ObservabilityError, calibrate_against_reference,
                                             reference_error_propagation)
from strapdown.calibration.session import calibrate_session
from strapdown.calibration.session_segments import read_segments, validate_segments

__all__ = ["PARAMETER_NAMES", "ImuCalibration", "TriadCalibration", "load_calibration",
           "save_calibration", "calibrate_accel", "local_gravity", "calibrate_gyro_rate_table",
           "calibrate_gyro_rotations", "gyro_bias_g_sensitivity", "ObservabilityError",
           "calibrate_against_reference", "reference_error_propagation", "calibrate_session",
           "read_segments", "validate_segments"]
