#!/usr/bin/env python3
"""Writes a long two-axis trajectory as a pdilc CSV (t,x,y in s, µm, µm) at 1 kHz.

Master x: rest, a velocity ramp shaped by the cubic smooth step 3s^2 - 2s^3, cruise, the mirror
ramp down, rest (the same profile as the built-in scenarios). Slave y = H sin(2 pi x / lambda):
a function of x, so it suits TDILC and PDILC alike. The cruise speed and wavelength are the same
for every duration, so a longer trial is the same motion with more periods of the sine: the
per-sample dynamics do not change, only N.

    bench/make_long_path.py SECONDS OUT.csv      # 6 -> 6001 samples, 60 -> 60001 samples
"""
import math
import sys

TS = 1e-3  # [s]
DWELL = 0.5  # rest at each end [s]
RAMP = 0.5  # each velocity ramp [s]
SPEED = 40.0  # cruise speed [µm/s]
HEIGHT = 50.0  # slave amplitude [µm]
WAVELENGTH = 90.0  # slave period along x [µm]


def master(t, length):
    """x(t) [µm] of the rest-to-rest move over `length` µm."""
    move = length / SPEED + RAMP  # duration of the move [s]

    def ramp_distance(tau):  # distance covered tau seconds into the up-ramp
        s = min(max(tau / RAMP, 0.0), 1.0)
        # integral of V (3 s^2 - 2 s^3) over time: V RAMP (s^3 - s^4 / 2)
        return SPEED * RAMP * (s**3 - 0.5 * s**4)

    tau = t - DWELL
    if tau <= 0.0:
        return 0.0
    if tau >= move:
        return length
    half = SPEED * RAMP / 2.0  # distance of one ramp
    if tau < RAMP:
        return ramp_distance(tau)
    if tau > move - RAMP:
        return length - ramp_distance(move - tau)
    return half + SPEED * (tau - RAMP)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: make_long_path.py SECONDS OUT.csv")
    seconds = float(sys.argv[1])
    if not seconds > 2.0 * (DWELL + RAMP):
        sys.exit("make_long_path.py: SECONDS = %s: expected > %g" % (sys.argv[1], 2 * (DWELL + RAMP)))
    length = SPEED * (seconds - 2.0 * DWELL - RAMP)
    n = int(round(seconds / TS)) + 1
    with open(sys.argv[2], "w") as f:
        f.write("# smooth-step master x over %.6g um, slave y = %g sin(2 pi x / %g), %g s\n"
                % (length, HEIGHT, WAVELENGTH, seconds))
        f.write("t,x,y\n")
        for k in range(n):
            t = k * TS
            x = master(t, length)
            y = HEIGHT * math.sin(2.0 * math.pi * x / WAVELENGTH)
            f.write("%.3f,%.9g,%.9g\n" % (t, x, y))


if __name__ == "__main__":
    main()
