"""Sensor diagnostics of a redundant sensor block (thesis 3.4 end, conclusions; SPEC section 8).

:mod:`~strapdown.diagnostics.block`
    Redundant blocks of n >= 4 single-axis sensors (presets ``triad_skew``,
    ``cone6``, ``two_triads``), measurement and parity matrices, least squares.
:mod:`~strapdown.diagnostics.faults`
    Fault models to inject: bias step, ramp, scale jump, stuck, noise increase,
    spikes, loss.
:mod:`~strapdown.diagnostics.parity`
    Parity-space detector: windowed χ² energy and bias-GLR tests with the threshold
    from a false-alarm probability, isolation, exclusion and reconfiguration.
:mod:`~strapdown.diagnostics.learned`
    The thesis's learned detector: an MLP (scikit-learn, optional extra
    ``strapdown[diagnostics]``) trained on simulated windows; save/load checked
    against the block.
:mod:`~strapdown.diagnostics.switchover`
    Navigation on a redundant block with detection and switch-over to the healthy set.
:mod:`~strapdown.diagnostics.evaluate`
    Detection probability, false-alarm rate, delay and isolation tables; ROC curves.
"""
from strapdown.diagnostics.block import RedundantBlock, load_block
from strapdown.diagnostics.faults import Fault, fault_mask, inject
from strapdown.diagnostics.parity import DetectionResult, ParityDetector
from strapdown.diagnostics.switchover import RedundantNavResult, navigate_redundant

__all__ = ["RedundantBlock", "load_block", "Fault", "fault_mask", "inject", "DetectionResult",
           "ParityDetector", "RedundantNavResult", "navigate_redundant"]
