"""Motion: closed-form verification motions, segment profiles, aiding-sensor simulation.

Closed-form motions
    :mod:`~strapdown.motion.analytic` (stationary, coning, sculling, constant turn with
    exact ideal IMU output), built on :mod:`~strapdown.motion.analytic_motion` (the base
    class and the gravity options: ``gravity="somigliana"`` for NED navigators using normal
    gravity, ``gravity="j2"`` for ECI/ECEF navigators using J2 gravitation) and
    :mod:`~strapdown.motion.inertial_coning` (coning in the inertial frame);
    :mod:`~strapdown.motion.columns` names the columns of their frames.
Segment profiles
    Vehicle/aircraft trajectories from segments (TOML or Python), smooth, with exact ideal
    IMU by inverse strapdown: :mod:`~strapdown.motion.segments` (the segment and vibration
    types), :mod:`~strapdown.motion.profile_config` (their TOML schema),
    :mod:`~strapdown.motion.profile_builder` (segments to a motion model),
    :mod:`~strapdown.motion.profile_model` (the Chebyshev/Gauss–Legendre model),
    :mod:`~strapdown.motion.profile` (:class:`Profile`, :func:`load_profile`) and
    :mod:`~strapdown.motion.profile_benchmark` (the synthesis benchmark).
Aiding sensors
    :mod:`~strapdown.motion.aiding` simulates GNSS, radar, barometer and odometer
    measurements from a truth trajectory (schema :mod:`~strapdown.motion.aiding_config`,
    truth interpolation and epochs :mod:`~strapdown.motion.aiding_truth`).
"""
from .aiding import simulate_aiding
from .aiding_config import AIDING_SCHEMA
from .analytic import Coning, ConstantTurn, Sculling, Stationary
from .analytic_motion import GRAVITY_MODELS, AnalyticMotion
from .columns import INCREMENT_COLUMNS, RATE_COLUMNS, TRAJECTORY_COLUMNS
from .inertial_coning import coning_inertial, coning_inertial_increments
from .profile import Profile, load_profile
from .segments import Start

__all__ = ["AnalyticMotion", "Stationary", "Coning", "Sculling", "ConstantTurn",
           "coning_inertial", "coning_inertial_increments", "TRAJECTORY_COLUMNS",
           "RATE_COLUMNS", "INCREMENT_COLUMNS", "GRAVITY_MODELS", "Profile", "Start",
           "load_profile", "AIDING_SCHEMA", "simulate_aiding"]
