#!/usr/bin/python3
"""A lab-style log made outside the emulator's chain: four strain-gauge
channels (two on the tube's mount, two on the base's), POURS pours of MASS kg
at 0.01 kg/s with grains landing as a Poisson train, each mount a damped
oscillator (impulse-invariant, so a free ring decays at exactly the given
frequency and damping), white gauge noise and a little 50 Hz mains, written
as a LabVIEW text file (tab separated, decimal comma, one time column).

    bench/calibrate/outside_log.py OUT.lvm [--pours 3] [--wait 20] [--ring 10]
        [--base-hz 80 --base-zeta 0.05 --wall-hz 50.8 --wall-zeta 0.03] [--seed 1]

--ring sets each pour's last impact so that the base ring starts at that many
times one gauge's noise (and the wall's at that times 0.6). It shares no code
with the emulator: it is a check of `rig calibrate` on a log it did not make.
"""
import argparse

import numpy as np


def mount(x, f0, zeta, rate):
    """y'' + 2 zeta w y' + w^2 y = w^2 x, impulse-invariant poles, unit DC gain."""
    w = 2 * np.pi * f0
    wd = w * np.sqrt(1 - zeta * zeta)
    r = np.exp(-zeta * w / rate)
    a1, a2 = -2 * r * np.cos(wd / rate), r * r
    b0 = 1 + a1 + a2
    y = np.zeros_like(x)
    y1 = y2 = x[0]
    for n in range(len(x)):  # a plain loop: numpy has no IIR filter without scipy
        yn = b0 * x[n] - a1 * y1 - a2 * y2
        y[n] = yn
        y2, y1 = y1, yn
    return y


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--pours", type=int, default=3)
    ap.add_argument("--mass", type=float, default=0.05)
    ap.add_argument("--wait", type=float, default=20.0)
    ap.add_argument("--pre", type=float, default=10.0)
    ap.add_argument("--ring", type=float, default=10.0)
    ap.add_argument("--noise", type=float, default=2e-4, help="kg, white, per gauge")
    ap.add_argument("--base-hz", type=float, default=80.0)
    ap.add_argument("--base-zeta", type=float, default=0.05)
    ap.add_argument("--wall-hz", type=float, default=50.8)
    ap.add_argument("--wall-zeta", type=float, default=0.03)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rate, flux, g = 2000.0, 0.01, 9.81
    rng = np.random.default_rng(a.seed)
    pour = a.mass / flux
    n = int(round((a.pre + a.pours * (pour + a.wait)) * rate))
    t = np.arange(n) / rate
    grain = 8.4e-5  # kg: a 4 mm glass bead
    load = np.zeros(n)   # the bed's mass at rest on the base (kg)
    kicks = np.zeros(n)  # impulses of landing grains, as kg over one sample
    for p in range(a.pours):
        t0 = a.pre + p * (pour + a.wait)
        inside = (t >= t0) & (t < t0 + pour)
        load += np.clip((t - t0) / pour, 0.0, 1.0) * a.mass
        lands = np.sort(rng.uniform(t0, t0 + pour, int(a.mass / grain)))
        lands[-1] = t0 + pour  # the last grain lands at the pour's end
        idx = np.minimum((lands * rate).astype(int), n - 1)
        # An impulse J rings a mount to about w J / g kg; scale the train so the last rings to --ring x noise.
        w = 2 * np.pi * a.base_hz
        j_last = a.ring * a.noise * 2 * g / w  # two gauges share the path
        np.add.at(kicks, idx, rng.uniform(0.3, 1.0, len(idx)) * j_last / g * rate)
        kicks[idx[-1]] = j_last / g * rate
        del inside
    wall_share = 0.06
    base_in = (1 - wall_share) * load + kicks
    wall_in = wall_share * load + 0.6 * kicks * (a.wall_hz / a.base_hz)
    base = mount(base_in, a.base_hz, a.base_zeta, rate)
    wall = mount(wall_in, a.wall_hz, a.wall_zeta, rate)
    hum = lambda: 0.3 * a.noise * np.sin(2 * np.pi * 50 * t + rng.uniform(0, 2 * np.pi))
    ch = [0.5 * wall + a.noise * rng.standard_normal(n) + hum(), 0.5 * wall + a.noise * rng.standard_normal(n) + hum(),
          0.5 * base + a.noise * rng.standard_normal(n) + hum(), 0.5 * base + a.noise * rng.standard_normal(n) + hum()]
    names = ["Tube gauge A", "Tube gauge B", "Base gauge A", "Base gauge B"]
    with open(a.out, "w", newline="\r\n") as f:
        head = ["LabVIEW Measurement\t", "Writer_Version\t2", "Reader_Version\t2", "Separator\tTab", "Decimal_Separator\t,",
                "Multi_Headings\tNo", "X_Columns\tOne", "Time_Pref\tRelative", "Operator\tlab", "Date\t2026/12/24",
                "Time\t10:00:00,0", "***End_of_Header***\t", "\t", "Channels\t4\t\t\t\t",
                "Samples\t" + "\t".join([str(n)] * 4) + "\t", "Date\t" + "\t".join(["2026/12/24"] * 4) + "\t",
                "Time\t" + "\t".join(["10:00:00,0"] * 4) + "\t", "Y_Unit_Label\t" + "\t".join(["kg"] * 4) + "\t",
                "X_Dimension\t" + "\t".join(["Time"] * 4) + "\t", "X0\t" + "\t".join(["0,0000000000000000E+0"] * 4) + "\t",
                "Delta_X\t" + "\t".join(["5,000000E-4"] * 4) + "\t", "***End_of_Header***\t\t\t\t\t",
                "X_Value\t" + "\t".join(names) + "\tComment"]
        f.write("\n".join(head) + "\n")
        rows = np.column_stack([t] + ch)
        for r in rows:
            f.write(("%.4f\t%.7f\t%.7f\t%.7f\t%.7f\n" % tuple(r)).replace(".", ","))


if __name__ == "__main__":
    main()
