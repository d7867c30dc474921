#!/usr/bin/env python3
"""Writes a simulated six-axis IMU log as a user's CSV: t (s), gx, gy, gz (deg/s),
ax, ay, az (g), for the README's `gyronoise imu` example.

The noise is Kalibr's IMU noise model (https://github.com/ethz-asl/kalibr/wiki/IMU-Noise-Model)
with the values of the EuRoC MAV dataset's ADIS16448 imu.yaml, so the fitted values can
be checked against a known truth:
  gyroscope_noise_density      1.6968e-04 rad/s/sqrt(Hz)   white rate noise, per-sample
                                                         std sigma_g * sqrt(rate)
  gyroscope_random_walk        1.9393e-05 rad/s^2/sqrt(Hz) bias random walk, per-sample
                                                         step sigma_bg * sqrt(1 / rate)
  accelerometer_noise_density  2.0000e-03 m/s^2/sqrt(Hz)
  accelerometer_random_walk    3.0000e-03 m/s^3/sqrt(Hz)
Seeded (numpy's PCG64), so the same file comes out every time.

Usage: examples/imu_csv.py OUT.csv [--rate-hz 100] [--hours 1] [--seed 1]
"""

import argparse

import numpy as np

G = 9.80665  # m/s^2 per g
GYRO_ND, GYRO_RW = 1.6968e-04, 1.9393e-05
ACCEL_ND, ACCEL_RW = 2.0e-3, 3.0e-3


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out")
    p.add_argument("--rate-hz", type=float, default=100.0)
    p.add_argument("--hours", type=float, default=1.0)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    rng = np.random.default_rng(a.seed)
    n = int(round(a.hours * 3600 * a.rate_hz))
    dt = 1.0 / a.rate_hz
    t = np.arange(n) * dt

    def axis(nd, rw):
        bias = np.cumsum(rng.standard_normal(n)) * rw * np.sqrt(dt)
        return bias + rng.standard_normal(n) * nd / np.sqrt(dt)

    gyro = [np.degrees(axis(GYRO_ND, GYRO_RW)) for _ in range(3)]  # deg/s
    accel = [axis(ACCEL_ND, ACCEL_RW) / G for _ in range(3)]  # g
    accel[2] += 1.0  # gravity on z
    cols = np.column_stack([t] + gyro + accel)
    np.savetxt(
        a.out,
        cols,
        fmt=["%.4f"] + ["%.9e"] * 6,
        delimiter=",",
        header="t,gx,gy,gz,ax,ay,az",
        comments="",
    )


if __name__ == "__main__":
    main()
