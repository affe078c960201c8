#!/usr/bin/python3
"""A motion file for `armctl identify` benchmarks (BENCHMARKS.md: identification).

The thesis arm (Table 2.2) along a 5-harmonic Fourier trajectory per joint (0.2 Hz base),
torques from the arm's inverse dynamics in base-parameter form, Gaussian noise on the angles and
torques. Usage: fourier_motion.py OUT.csv [--samples N] [--rate HZ] [--q-noise RAD]
[--u-noise NM] [--seed S]
"""
import argparse
import math
import random


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--samples", type=int, default=100000)
    parser.add_argument("--rate", type=float, default=1000.0)
    parser.add_argument("--q-noise", type=float, default=3e-5)
    parser.add_argument("--u-noise", type=float, default=0.05)
    parser.add_argument("--seed", type=int, default=3)
    a = parser.parse_args()
    random.seed(a.seed)
    m1, m2, l1, lc1, lc2, i1, i2, g, d1, d2 = 23.902, 3.88, 0.45, 0.091, 0.048, 1.266, 0.093, 9.81, 5.0, 5.0
    j1 = i1 + i2 + m1 * lc1**2 + m2 * (l1**2 + lc2**2)
    j12, j2 = m2 * l1 * lc2, i2 + m2 * lc2**2
    mg1, mg2 = (m1 * lc1 + m2 * l1) * g, m2 * lc2 * g
    w = 2 * math.pi * 0.2
    with open(a.out, "w") as f:
        f.write("t,q1,q2,u1,u2\n")
        for k in range(a.samples):
            t = k / a.rate
            q, qd, qdd = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
            for j in range(2):
                for harmonic in range(1, 6):
                    amp_s = 0.25 / harmonic * (1 if j == 0 else -0.8)
                    amp_c = 0.15 / harmonic * (0.7 if j == 0 else 1.0)
                    wl = w * harmonic
                    ph = wl * t + 0.3 * j
                    q[j] += amp_s * math.sin(ph) + amp_c * math.cos(ph)
                    qd[j] += wl * (amp_s * math.cos(ph) - amp_c * math.sin(ph))
                    qdd[j] += -wl * wl * (amp_s * math.sin(ph) + amp_c * math.cos(ph))
            s1, s2, c2 = math.sin(q[0]), math.sin(q[1]), math.cos(q[1])
            s12 = math.sin(q[0] + q[1])
            u1 = (j1 * qdd[0] + j12 * (c2 * (2 * qdd[0] + qdd[1]) - s2 * (2 * qd[0] * qd[1] + qd[1]**2))
                  + j2 * qdd[1] - mg1 * s1 - mg2 * s12 + d1 * qd[0])
            u2 = j12 * (c2 * qdd[0] + s2 * qd[0]**2) + j2 * (qdd[0] + qdd[1]) - mg2 * s12 + d2 * qd[1]
            f.write("%.17g,%.17g,%.17g,%.17g,%.17g\n" % (
                t, q[0] + random.gauss(0, a.q_noise), q[1] + random.gauss(0, a.q_noise),
                u1 + random.gauss(0, a.u_noise), u2 + random.gauss(0, a.u_noise)))


if __name__ == "__main__":
    main()
