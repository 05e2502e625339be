#!/usr/bin/python3
"""Makes the identification data sets in problems/iibm_axis1/data/ (deterministic, seeded).

  eq1     writes eq1_analyzer_0p1_6hz.csv: the paper's eq. (1), G(s) = 9.1095 / (s (s + 25.133)),
          sampled at 80 log-spaced points over 0.1-6 Hz (like an HP 3562A log swept sine). It is
          DERIVED from eq. (1): the paper's raw analyzer measurements are not available.
  noise   reads a noise-free model response (the CSV of `frlq model --bode`) and writes it with
          multiplicative complex noise H * (1 + s (n1 + j n2)), n1, n2 ~ N(0, 1), plus a few
          outliers (fixed indices, fixed factors), seeded.

Usage:
  make_identification_data.py eq1 OUT.csv
  make_identification_data.py noise IN.csv OUT.csv --seed 20261213 --noise 0.02
"""
import argparse
import sys

import numpy as np

EQ1_GAIN = 9.1095
EQ1_POLE_RAD_S = 25.133


def write_eq1(path):
    f_hz = np.logspace(np.log10(0.1), np.log10(6.0), 80)
    s = 2j * np.pi * f_hz
    g = EQ1_GAIN / (s * (s + EQ1_POLE_RAD_S))
    with open(path, "w") as out:
        out.write("# Derived from eq. (1) of Lee & Rutherford (1999): G(s) = 9.1095/(s(s+25.133)),\n")
        out.write("# 80 log-spaced points over 0.1-6 Hz (HP 3562A-like swept sine). NOT measured\n")
        out.write("# data: the paper's raw analyzer measurements are not available.\n")
        out.write("# Made by scripts/make_identification_data.py eq1 (numpy %s).\n" % np.__version__)
        out.write("frequency_hz,magnitude_db,phase_deg\n")
        for f, value in zip(f_hz, g):
            out.write("%.10g,%.10g,%.10g\n" % (f, 20 * np.log10(abs(value)),
                                             np.degrees(np.angle(value))))


# Outliers: (index into the sweep, complex factor). Chosen spread over the band: a +6 dB glitch,
# a phase slip of 30 degrees, a -8 dB dropout and a combined one.
OUTLIERS = [(40, 2.0), (120, np.exp(1j * np.radians(30.0))), (200, 10 ** (-8 / 20)),
            (260, 1.5 * np.exp(-1j * np.radians(20.0)))]


def add_noise(source, path, seed, noise):
    data = np.genfromtxt(source, delimiter=",", names=True)
    h = data["real"] + 1j * data["imag"]
    rng = np.random.default_rng(seed)
    n = rng.standard_normal((2, h.size))
    noisy = h * (1.0 + noise * (n[0] + 1j * n[1]))
    for index, factor in OUTLIERS:
        if index < h.size:
            noisy[index] *= factor
    with open(path, "w") as out:
        out.write("# Synthetic sweep of the 13th-order IIBM model with the parameters of\n")
        out.write("# synthetic_sweep_true_parameters.yaml; multiplicative complex noise %.3g "
                  "(per component),\n" % noise)
        out.write("# outliers at rows %s; numpy default_rng(%d).\n"
                  % (", ".join(str(i) for i, _ in OUTLIERS), seed))
        out.write("# Made by scripts/make_identification_data.sh (numpy %s).\n" % np.__version__)
        out.write("frequency_hz,omega_rad_s,real,imag\n")
        for f, w, value in zip(data["frequency_hz"], data["omega_rad_s"], noisy):
            out.write("%.10g,%.10g,%.10g,%.10g\n" % (f, w, value.real, value.imag))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    eq1 = sub.add_parser("eq1")
    eq1.add_argument("out")
    noise = sub.add_parser("noise")
    noise.add_argument("source")
    noise.add_argument("out")
    noise.add_argument("--seed", type=int, default=20261213)
    noise.add_argument("--noise", type=float, default=0.02)
    args = parser.parse_args(argv)
    if args.command == "eq1":
        write_eq1(args.out)
    else:
        add_noise(args.source, args.out, args.seed, args.noise)


if __name__ == "__main__":
    main(sys.argv[1:])
