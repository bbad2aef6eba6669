"""Calibration of the sensor block (thesis 3.5; SPEC section 7).

:mod:`~strapdown.calibration.model`: the triad model ``u = K x + b (+ G f)``,
:class:`TriadCalibration`, :class:`ImuCalibration` and the calibration file.
"""
from strapdown.calibration.model import (PARAMETER_NAMES, ImuCalibration, TriadCalibration,
                                         load_calibration, save_calibration)

__all__ = ["PARAMETER_NAMES", "ImuCalibration", "TriadCalibration", "load_calibration",
           "save_calibration"]
