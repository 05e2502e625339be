#!/usr/bin/python3
"""Synthetic measured frequency response of the two-mass belt axis (problems/two_mass_belt).

Writes data/sweep_0p5_300hz.csv: the response from the command u (V) to the motor encoder
(motor_position_m = r * theta, m) of the model in ../model.yaml with the TRUE parameters of
data/true_parameters.yaml, at 200 log-spaced frequencies over 0.5-300 Hz, with multiplicative
complex noise H (1 + 0.01 (n1 + j n2)), n1, n2 ~ N(0, 1) from numpy default_rng(20261217).

The response is computed here from the equations of motion written out by hand (not by frlq),
so that the identification test also cross-checks the model assembly:
  J_m th'' = K_u u - b_m th' + r [k (x - r th) + b_belt (x' - r th')]
  m_c x''  = -b_c x' - k (x - r th) - b_belt (x' - r th')
  k = EA / (L_span + d) + EA / (L_span - d)          (two belt spans in parallel)
Usage: make_data.py [OUTPUT_DIR]   (default: the directory of this script)
"""
import os
import sys

import numpy as np

NOMINAL = dict(J_m=3.0e-4, b_m=2.0e-4, r=0.02, K_u=1.0, m_c=8.0, b_c=15.0, EA=6.0e4,
               b_belt=16.0, L_span=0.5, position_offset_m=0.0)


def read_true_parameters(path):
    """The flat 'parameters: {name: value}' override file (tiny YAML subset, no PyYAML needed)."""
    values = dict(NOMINAL)
    inside = False
    with open(path) as f:
        for line in f:
            text = line.split("#", 1)[0].rstrip()
            if not text.strip():
                continue
            if text.startswith("parameters:"):
                inside = True
                continue
            if inside and text.startswith("  ") and ":" in text:
                name, value = text.strip().split(":", 1)
                values[name.strip()] = float(value)
    return values


def motor_encoder_response(p, omega):
    s = 1j * omega
    d = p["position_offset_m"]
    k = p["EA"] / (p["L_span"] + d) + p["EA"] / (p["L_span"] - d)
    r = p["r"]
    c = p["b_belt"]
    out = np.empty(omega.shape, dtype=complex)
    for i, si in enumerate(s):
        # [J s^2 + b_m s + r^2 (k + c s),  -r (k + c s)] [th]   [K_u u]
        # [-(k + c s) r,  m s^2 + b_c s + (k + c s)]     [x ] = [0    ]
        K = k + c * si
        M = np.array([[p["J_m"] * si**2 + p["b_m"] * si + r * r * K, -r * K],
                      [-r * K, p["m_c"] * si**2 + p["b_c"] * si + K]])
        th, _x = np.linalg.solve(M, np.array([p["K_u"], 0.0]))
        out[i] = r * th
    return out


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out_dir = sys.argv[1] if len(sys.argv) > 1 else here
    p = read_true_parameters(os.path.join(here, "true_parameters.yaml"))
    hz = np.logspace(np.log10(0.5), np.log10(300.0), 200)
    omega = 2 * np.pi * hz
    H = motor_encoder_response(p, omega)
    rng = np.random.default_rng(20261217)
    H = H * (1 + 0.01 * (rng.standard_normal(hz.size) + 1j * rng.standard_normal(hz.size)))
    path = os.path.join(out_dir, "sweep_0p5_300hz.csv")
    with open(path, "w") as f:
        f.write("# Synthetic sweep of problems/two_mass_belt/model.yaml with the parameters of\n"
                "# data/true_parameters.yaml; output motor_position_m per command volt;\n"
                "# multiplicative complex noise 0.01 per component, numpy default_rng(20261217).\n"
                "# Made by problems/two_mass_belt/data/make_data.py (numpy %s).\n" % np.__version__)
        f.write("frequency_hz,omega_rad_s,real,imag\n")
        for k in range(hz.size):
            f.write("%.10g,%.10g,%.10g,%.10g\n" % (hz[k], omega[k], H[k].real, H[k].imag))
    print("wrote", path)


if __name__ == "__main__":
    main()
