"""FastSAR's exact CPU backprojector on the pixel and pulse counts of one sarmoco chip.

Usage (inside the venv that scripts/fastsar-bench makes):
  python fastsar_bench.py ROWS COLS PULSES RANGE_SAMPLES ROUNDS

Forms a ROWS x COLS grid (azimuth x ground range, 0.25 m x 0.9616 m: the `ideal` scene's
0.25 m x 0.833 m slant grid about its centre target at 10 km) from PULSES pulses of
RANGE_SAMPLES frequency samples (150 MHz about 9.6 GHz), along a straight track at 5 km
altitude, 0.25 m between pulses, with fastsar.ExactFormer(backend="cpu", interp="cubic",
upsample 8: its defaults). Every pixel sums every pulse, so one call forms
ROWS x COLS x PULSES pixel-pulse pairs, range compression included. The phase history is
seeded noise: the kernel's time does not depend on the signal.

Prints one line per round and a last line `fastsar: ... pairs/CPU-s` with the median of the
rounds in process CPU time (time.process_time), the unit sarmoco's bp_throughput example
reports. Run with OMP_NUM_THREADS=1 for one core.
"""

import sys
import time

import numpy as np

import fastsar


def main():
    if len(sys.argv) != 6:
        sys.exit("error: usage: fastsar_bench.py ROWS COLS PULSES RANGE_SAMPLES ROUNDS")
    nx, ny, pulses, k, rounds = (int(a) for a in sys.argv[1:])
    f0, bandwidth = 9.6e9, 150e6
    centre = np.array([600.0, 8660.254, 0.0])
    x = centre[0] + (np.arange(pulses) - pulses / 2) * 0.25
    ant = np.stack([x, np.zeros(pulses), np.full(pulses, 5000.0)], axis=1)
    rng = np.random.default_rng(1)
    signal = rng.standard_normal((pulses, k)) + 1j * rng.standard_normal((pulses, k))
    signal = signal.astype(np.complex64)
    former = fastsar.ExactFormer(
        ant, f0 - bandwidth / 2, bandwidth / k, k, nx, ny, 0.25, 0.9616,
        backend="cpu", center=centre, ref=np.linalg.norm(ant - centre, axis=1))
    print(f"fastsar {fastsar.__version__}: tile {former.tile}, predicted range-expansion "
          f"error {former.predicted_error_db:.1f} dB")
    former(signal)  # the first call compiles and loads the C++ kernel
    pairs = nx * ny * pulses
    cpu = []
    for r in range(rounds):
        c, w = time.process_time(), time.perf_counter()
        image = former(signal)
        c, w = time.process_time() - c, time.perf_counter() - w
        if not np.isfinite(image).all():
            sys.exit("error: FastSAR's image has non-finite pixels")
        print(f"round {r}: fastsar {pairs / c:.3e} pairs/CPU-s ({pairs / w:.3e}/wall-s)")
        cpu.append(c)
    c = sorted(cpu)[len(cpu) // 2]
    print(f"fastsar: {nx} x {ny} pixels from {pulses} pulses, {pairs} pairs: median {pairs / c:.3e} pairs/CPU-s")


if __name__ == "__main__":
    main()
