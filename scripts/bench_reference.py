#!/usr/bin/env python3
"""What an engineer would write instead of deckvib's linear hot paths, timed on the same
machine in the same run, so BENCHMARKS.md can state ratios that survive a change of machine.

The cabin is the one of analysis/benches/linear.rs (4,000 kg, 4 mounts, per-mount damping
ratio 5 %, loss factor 5 % for the hysteretic sweep). Its M and K come from deckvib's own
modal report (`deckvib-worker analyze modal`, path in argv[1]); C is assembled here from the
mounts (c = 2 zeta sqrt(k m / N) per mount and axis, T = [I, -skew(r - cog)]), and K is
assembled the same way and checked against deckvib's, so the reference solves the same
problem and not just one of the same size.

Prints one JSON object per line: {"name": ..., "median_s": ..., "what": ...}.
"""

import json
import sys
import timeit

import numpy as np
import scipy.linalg

N_FREQS = 1000


def skew(r):
    x, y, z = r
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def bench_cabin():
    positions = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
    mass, cog = 4000.0, np.array([0.1, 0.0, 1.2])
    k = np.array([4e5, 4e5, 1e6])
    zeta = 0.05
    c = 2.0 * zeta * np.sqrt(k * mass / len(positions))
    kk = np.zeros((6, 6))
    cc = np.zeros((6, 6))
    for x, y in positions:
        t = np.hstack([np.eye(3), -skew(np.array([x, y, 0.0]) - cog)])
        kk += t.T @ np.diag(k) @ t
        cc += t.T @ np.diag(c) @ t
    return kk, cc


def median_time(fn, number):
    runs = timeit.repeat(fn, number=number, repeat=15)
    return float(np.median(runs)) / number


def main():
    report = json.load(open(sys.argv[1]))
    result = report["result"]
    m = np.array(result["mass_matrix"])
    k_deckvib = np.array(result["stiffness_matrix"])
    k, c = bench_cabin()
    err = np.abs(k - k_deckvib).max() / np.abs(k_deckvib).max()
    if err > 1e-12:
        sys.exit(f"the reference's K differs from deckvib's by {err:.3e}: not the same cabin")
    freqs_ref = [md["frequency_hz"] for md in result["modes"]]
    w2, _ = scipy.linalg.eigh(k, m)
    ferr = np.abs(np.sqrt(w2) / (2 * np.pi) - freqs_ref).max() / max(freqs_ref)
    if ferr > 1e-10:
        sys.exit(f"scipy's frequencies differ from deckvib's by {ferr:.3e}")

    out = []
    out.append({
        "name": "scipy.linalg.eigh(K, M)",
        "pairs_with": "modal/eigen_only_4_mounts",
        "median_s": median_time(lambda: scipy.linalg.eigh(k, m), 2000),
    })

    minv = np.linalg.inv(m)
    a_state = np.block([[np.zeros((6, 6)), np.eye(6)], [-minv @ k, -minv @ c]])

    def modal_with_damping():
        w2, phi = scipy.linalg.eigh(k, m)
        lam = np.linalg.eigvals(np.block([[np.zeros((6, 6)), np.eye(6)],
                                          [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]]))
        return w2, phi, -lam.real / np.abs(lam)

    out.append({
        "name": "eigh(K, M) + eigvals of the 12x12 state matrix (damping ratios)",
        "pairs_with": "modal/full_result_4_mounts",
        "median_s": median_time(modal_with_damping, 1000),
    })
    del a_state

    freqs = 0.1 * 1000.0 ** (np.arange(N_FREQS) / (N_FREQS - 1))
    w = 2 * np.pi * freqs

    def sweep(kc):
        b = kc[None, :, :] + 1j * w[:, None, None] * c[None, :, :]
        a = b - (w * w)[:, None, None] * m[None, :, :]
        g = np.linalg.inv(a)
        h = g @ b
        return g, h

    kh = k * (1 + 0.05j)
    out.append({
        "name": "batched np.linalg.inv + G @ B, 1,000 frequencies, hysteretic + viscous",
        "pairs_with": "frf/h_and_g_1000_freqs",
        "median_s": median_time(lambda: sweep(kh), 20),
    })
    kv = k.astype(complex)
    out.append({
        "name": "batched np.linalg.inv + G @ B, 1,000 frequencies, viscous",
        "pairs_with": "frf/h_and_g_1000_freqs_viscous_superposition",
        "median_s": median_time(lambda: sweep(kv), 20),
    })
    for o in out:
        print(json.dumps(o))


if __name__ == "__main__":
    main()
