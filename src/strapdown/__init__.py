"""strapdown: strapdown inertial navigation and INS/GNSS integration.

Frames
------
Frame letters used in names (``mat_nb``, ``vec_n``, ``w_ie_e`` ...):

i
    Earth-centred inertial (ECI). Coincides with ECEF at the start of a run
    (``t = t0``) and does not rotate; z along the Earth's rotation axis.
e
    Earth-centred Earth-fixed (ECEF), WGS-84.
n
    Navigation (local-level) frame: North, East, Down (NED) at the vehicle.
b
    Body frame of the sensor block: x forward, y right, z down (FRD). Other
    sensor axes (e.g. ``RFU``, ``FLU`` or the thesis's ``FUR``: x forward,
    y up, z starboard) are converted to FRD at input.

Names
-----
``mat_ab``
    Direction cosine matrix projecting frame-b vectors onto frame a:
    ``vec_a = mat_ab @ vec_b``.
``q_ab``
    The same rotation as a unit quaternion, scalar first ``[w, x, y, z]``,
    composed by the Hamilton product: ``q_ac = q_ab ⊗ q_bc``.
``w_ab_c``
    Angular rate of frame b relative to frame a, resolved in frame c [rad/s].
``rv``
    Rotation vector: axis times angle [rad].

Sign conventions: Euler angles are roll, pitch, heading with
``mat_nb = Rz(heading) Ry(pitch) Rx(roll)``; heading is measured clockwise
from north, pitch positive nose-up, roll positive right wing down. Specific
force is ``f = a - g`` (about ``[0, 0, -9.8]`` m/s² for a level body at rest).

Units
-----
SI inside the library: s, m, m/s, m/s², rad, rad/s. Math functions
(:mod:`strapdown.earth`, :mod:`strapdown.rotation`) take radians. DataFrames and
the command line give latitude, longitude, roll, pitch and heading in degrees.
Catalogue units (°/h, °/√h, mg, ppm) appear only at the boundary (configuration
files), carry an explicit unit string and are converted once.

Data types
----------
All are pandas DataFrames indexed by time ``t`` [s] (column names compatible
with pyins where they overlap), except that the IMU readers return
:class:`strapdown.io.ImuData` -- contiguous arrays ``t, gyro, accel`` plus the
kind, source, axes and time scale -- whose :meth:`~strapdown.io.ImuData.to_frame`
is the DataFrame below and :meth:`~strapdown.io.ImuData.from_frame` its inverse
(pyins's ``theta_*``/``dv_*`` increment frames too; both ways with
:mod:`strapdown.io.pyins_frames`):

IMU, rates
    ``gyro_x, gyro_y, gyro_z`` [rad/s], ``accel_x, accel_y, accel_z`` [m/s²]
    sampled at ``t``.
IMU, increments
    ``dtheta_x, dtheta_y, dtheta_z`` [rad], ``dv_x, dv_y, dv_z`` [m/s]: the
    integrals of the rate and specific force over ``(t_prev, t]``. The first
    row's ``t`` is the initial time; its increment is not used.
Trajectory
    ``lat, lon`` [deg], ``alt`` [m, ellipsoidal], ``VN, VE, VD`` [m/s],
    ``roll, pitch, heading`` [deg], ``q_w, q_x, q_y, q_z`` (``q_nb``). Files
    are written with full float64 precision (``%.17g``).
GNSS fixes
    ``lat, lon, alt`` [deg, deg, m], optional ``sigma_n, sigma_e, sigma_d`` [m],
    optional ``VN, VE, VD`` [m/s] with ``sigma_vn, sigma_ve, sigma_vd``.
Odometer
    ``speed`` [m/s] (forward, signed), optional ``sigma_speed`` [m/s].
Filter outputs (:func:`strapdown.estimation.integration.integrate`)
    σ per error state at each measurement epoch (``pos_n, pos_e, pos_d`` [m],
    ``vel_n, vel_e, vel_d`` [m/s], ``att_n, att_e, att_d`` [rad], ``bg_*``
    [rad/s], ``ba_*`` [m/s²], ``sg_*``, ``sa_*`` [-] ...); innovations (one row
    per measurement: ``type, row, accepted, nis, threshold, nu_i, s_i, nnu_i``);
    rejected measurements. Error states are *estimated minus true*, the
    attitude error ``phi`` with ``C_nb_est = (I - [phi x]) C_nb``.

Subpackages
-----------
earth, rotation
    WGS-84 model; attitude parameterizations (numpy and numba forms).
mechanization
    The navigation computer: attitude algorithms and integrators, coning and
    sculling, NED and ECI navigation equations, the chunked :class:`Navigator`.
imu
    Inertial sensor error models (biases, Gauss-Markov and flicker bias
    instability, noise, scale factors, misalignment angles, g-sensitivity,
    quantization, bandwidth, saturation, temperature, lever arms) and presets
    (thesis Table 3.1 grades, STIM300, ADIS16485, HG1700, navigation grade).
motion
    Closed-form motions and segment profiles with exact ideal IMU output;
    GNSS, radar, barometer and odometer simulation.
io
    Readers and writers of the formats above and of the field's own (RTKLIB,
    NMEA, u-blox UBX, KF-GINS, PSINS, NaveGo, ROS bags, KML/GPX/GeoJSON), found
    by content (:func:`strapdown.io.load_imu`, :func:`strapdown.io.load_gnss`),
    with validation; time scales (GPS week, leap seconds, Unix).
config
    TOML configuration with units (pint), validated against schemas.
estimation
    Kalman-family filters (KF, sequential, adaptive, Jazwinski, set-membership,
    RTS), the phi-angle INS error model, INS/GNSS integration with ZUPT,
    odometer and non-holonomic aiding, standstill detection.
analysis
    Studies (errors versus step and method, autonomous compensation), Allan
    deviation, error metrics.
report
    Self-contained HTML reports (interactive, offline: ``--report DIR``) and the
    standard plots.
workflows
    The jobs behind the command line (navigate, simulate, convert, demo, bench,
    study).
"""
__version__ = "0.1.0"
