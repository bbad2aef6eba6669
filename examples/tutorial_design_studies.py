"""Tutorial: the design studies of the improved navigation computer, reproducing the thesis
figures (``strapdown study ...``; the sections of the specification, SPEC.md §1, §4, §6).

    python examples/tutorial_design_studies.py [--quick] [--out DIR]

Each study returns its tables and a matplotlib figure, written here as PNG:

=====================  ==================================  =================================
study                  thesis figure (SPEC.md section)      command line
=====================  ==================================  =================================
integration            Fig. 2.10, 2.11 (§6: error vs step   ``strapdown study integration``
                       and method; §1 integrators)
damping                Fig. 2.15, 2.16 (§4 damping)         ``strapdown study damping``
bandwidth              Fig. 3.3 (§6 coning error from       ``strapdown study bandwidth``
                       limited gyro bandwidth)
quantization           Fig. 3.4 (§6 level quantization vs   ``strapdown study quantization``
                       cycle length)
wordlength             Fig. 3.5 (§6 processor word length,  ``strapdown study wordlength``
                       optimal cycle / word length pair)
requirements           §6 requirement synthesis (0.1        ``strapdown study requirements``
                       arcsec/s, 3e-5 g, ±400 deg/s)
=====================  ==================================  =================================

Attitude errors and drifts are in arcsec and arcsec/s. ``--quick`` runs every study on a
few points (seconds); without it the defaults of the commands (minutes).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from strapdown.workflows.study import run_damping_study, run_integration_study
from strapdown.workflows.study_bandwidth import run_bandwidth_study, run_quantization_study
from strapdown.workflows.study_requirements import run_requirements_study
from strapdown.workflows.study_wordlength import run_wordlength_study

ARCSEC = math.pi / 180.0 / 3600.0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("tutorial-out") / "design-studies")
    parser.add_argument("--quick", action="store_true", help="a few points per study")
    args = parser.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    q = args.quick
    checks: dict[str, bool] = {}

    # Fig. 2.10 / 2.11: attitude error versus step, four equations and every method
    res, fig = run_integration_study(**(dict(steps=(0.005, 0.01, 0.02), duration=2.0)
                                        if q else {}))
    fig.savefig(out / "fig_2_10_2_11.png", dpi=80)
    e = res["fig_2_11"].set_index(["method", "step"])["heading_error_arcsec"].abs()
    steps = sorted(res["fig_2_11"]["step"].unique())
    order = math.log2(e[("rk4", steps[-1])] / e[("rk4", steps[-2])]) / math.log2(
        steps[-1] / steps[-2])
    print(f"Fig. 2.10: equations from the most to the least accurate: "
          f"{', '.join(res['ranking'])}")
    print(f"Fig. 2.11: RK4 heading error {e[('rk4', steps[0])]:.3g} arcsec at "
          f"{steps[0] * 1e3:g} ms, observed order {order:.2f} (4 expected)")
    checks["RK4 is of order 4"] = 3.5 < order < 4.5

    # Fig. 2.15 / 2.16: Schuler damping, peak ratio of the transients vs closed form
    res, fig = run_damping_study(**(dict(duration=12000.0, rate=1.0) if q else {}))
    fig.savefig(out / "fig_2_15_2_16.png", dpi=80)
    for _, p in res["peaks"].iterrows():
        print(f"Fig. 2.15/2.16: {p['mode']:8s} zeta {p['zeta']:.3f}: peak ratio measured "
              f"{p['measured_peak_ratio']:.4f}, closed form {p['predicted_peak_ratio']:.4f}")
    checks["damping matches the closed form"] = bool(
        (abs(res["peaks"]["measured_peak_ratio"] - res["peaks"]["predicted_peak_ratio"])
         < 0.01).all())

    # Fig. 3.3: drift of the modelled inertial frame vs coning frequency, limited bandwidth
    res, fig = run_bandwidth_study(**(dict(amplitudes_arcmin=(10.0,),
                                           freqs=(1.0, 10.0, 40.0, 100.0), periods=4,
                                           min_duration=0.2, workers=1) if q else {}),
                                   progress=False)
    fig.savefig(out / "fig_3_3.png", dpi=80)
    row = res["fig_3_3"].query("amplitude_arcmin == 10 and freq == 40").iloc[0]
    theta, omega = 10.0 / 60.0 * math.pi / 180.0, 2.0 * math.pi * 40.0
    undetected = omega * (1.0 - math.cos(theta)) / ARCSEC      # closed form, arcsec/s
    print(f"Fig. 3.3: 10 arcmin cone at 40 Hz: drift {row['exact']:.1f} arcsec/s with the "
          f"40 Hz gyro (gain {row['gain']:.3f}); undetected cone {row['undetected']:.1f} "
          f"arcsec/s, closed form Omega (1 - cos theta) = {undetected:.1f} arcsec/s")
    checks["undetected cone = closed form"] = abs(row["undetected"] / undetected - 1) < 1e-3

    # Fig. 3.4: drift from level quantization vs cycle length
    res, fig = run_quantization_study(**(dict(lsbs_arcsec=(0.0, 0.1, 1.0),
                                              cycles_ms=(1.0, 5.0, 10.0), periods=5, runs=2,
                                              workers=1) if q else {}), progress=False)
    fig.savefig(out / "fig_3_4.png", dpi=80)
    t = res["fig_3_4"].query("lsb_arcsec == 1.0").set_index(["carry", "cycle_ms"])
    c0 = min(res["fig_3_4"]["cycle_ms"])
    print(f"Fig. 3.4: 1 arcsec LSB at {c0:g} ms: drift {t.loc[(False, c0), 'drift_mean']:.3g} "
          f"arcsec/s when each reading's remainder is lost, "
          f"{t.loc[(True, c0), 'drift_mean']:.3g} arcsec/s when it is carried")

    # Fig. 3.5: drift vs cycle and processor word length; the optimal pair
    res, fig = run_wordlength_study(**(dict(cycles=(0.002, 0.005, 0.01), bits=(24, 32, 48),
                                            freqs=(2.0,), phases=(0.0,), duration=1.0,
                                            workers=1) if q else {}))
    fig.savefig(out / "fig_3_5.png", dpi=80)
    for _, o in res["optimum"].iterrows():
        text = (f"{o['bits']:.0f} bits at {o['cycle'] * 1e3:g} ms -> {o['min_total']:.3g} "
                "arcsec/s" if o["bits"] == o["bits"] else "not reached on this grid")
        print(f"Fig. 3.5: {o['algorithm']:10s} optimum for {o['required']} arcsec/s: {text}")
    rv = res["optimum"].set_index("algorithm").loc["rotvec"]
    checks["rotation vector meets 0.01 arcsec/s"] = bool(rv["min_total"] <= rv["required"])

    # requirement synthesis: permissible sensor errors for 0.1 arcsec/s and 3e-5 g
    res, fig = run_requirements_study(verify=not q)
    fig.savefig(out / "requirements.png", dpi=80)
    d = res["design"]
    print(f"requirements: total drift {res['total_drift_arcsec_s']:.3f} arcsec/s (criterion "
          f"{res['criterion']['drift_arcsec_s']}), accelerometer-equivalent "
          f"{res['total_accel_g']:.2e} g (criterion {res['criterion']['accel_g']}); design: "
          f"N = {d['N']}, cycle {d['cycle_s'] * 1e3:g} ms, {d['word_bits']} bits, gyro bias "
          f"{d['gyro_bias_rad_s'] / ARCSEC:.2g} arcsec/s")
    checks["requirements feasible"] = bool(res["feasible"])

    print(f"figures written to {out}")
    failed = [k for k, v in checks.items() if not v]
    if failed:
        print(f"check failed: {', '.join(failed)}")
        return 1
    print(f"check passed: {', '.join(checks)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
