#!/usr/bin/python3
"""Reference spectra for tests/frf/spectral_density_test.cc, computed by scipy.signal on the same
data (provenance: scipy.signal.csd / welch / coherence of the installed scipy, 1.10 on Debian 12).

usage: scipy_reference.py INPUT.csv OUTPUT.csv FS NPERSEG NOVERLAP WINDOW DETREND
INPUT has two columns x, y (no header); OUTPUT gets f, Pxx, Pyy, Re Pxy, Im Pxy, Cxy per line.
Exit status 77 when scipy cannot be imported (the test then skips)."""
import sys

try:
    import numpy as np
    import scipy
    import scipy.signal as signal
except ImportError:
    sys.exit(77)


def main():
    src, dst, fs, nperseg, noverlap, window, detrend = sys.argv[1:8]
    data = np.loadtxt(src, delimiter=",")
    x, y = data[:, 0], data[:, 1]
    fs, nperseg, noverlap = float(fs), int(nperseg), int(noverlap)
    window = {"rectangular": "boxcar"}.get(window, window)
    detrend = False if detrend == "none" else detrend
    kw = dict(fs=fs, window=window, nperseg=nperseg, noverlap=noverlap, detrend=detrend)
    f, pxx = signal.welch(x, **kw)
    _, pyy = signal.welch(y, **kw)
    _, pxy = signal.csd(x, y, **kw)
    _, cxy = signal.coherence(x, y, **kw)
    out = np.column_stack([f, pxx, pyy, pxy.real, pxy.imag, cxy])
    np.savetxt(dst, out, delimiter=",", fmt="%.17g")
    sys.stderr.write("scipy %s\n" % scipy.__version__)


main()
