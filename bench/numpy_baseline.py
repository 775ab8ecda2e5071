#!/usr/bin/env python3
"""Straightforward vectorised numpy implementation of the offline campaign (paper §8, eq 48-49),
on the same synthetic problem as `crates/aerofdi/benches/campaign.rs` (same splitmix64 stream):
n = 14 sensors, 14 faulty sensors x 50 amplitudes x 4 methods, 75 000 samples.

For every (sensor, amplitude) the faulty residuals r = r0 + a w_i of all samples are formed and the
four methods are evaluated on them with whole-array numpy operations (matrix products over the
samples, argmin/argmax over the sensors), as one would write the loop in numpy.

    python3 bench/numpy_baseline.py            # full protocol
    python3 bench/numpy_baseline.py --sensors 2   # first 2 faulty sensors only (time scales linearly)

Prints the time and the total correct isolations per method, to compare with the Rust bench's
line "correct isolations per method".
"""
import argparse
import time

import numpy as np

N, SAMPLES, AMPLITUDES = 14, 75_000, 50
MASK = (1 << 64) - 1


class Stream:
    """splitmix64 mapped to [-0.5, 0.5) with 53 bits, as in the Rust bench."""

    def __init__(self, seed):
        self.state = seed

    def next(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        z ^= z >> 31
        return (z >> 11) / float(1 << 53) - 0.5

    def array(self, count):
        return np.array([self.next() for _ in range(count)])


def problem():
    u = Stream(2021)
    w = np.eye(N)
    for k in range(N * N):
        x = 0.3 * u.next()
        if k // N != k % N:
            w[k // N, k % N] = -x
    b = u.array(N * N).reshape(N, N)
    s = b @ b.T / N + 0.5 * np.eye(N)
    sigma = 1.0 + u.array(N)
    l = np.linalg.cholesky(s)
    w_t = np.linalg.inv(l)
    z = 2.0 * u.array(SAMPLES * N).reshape(SAMPLES, N)
    r0 = z @ l.T
    a_max = 4.0 * sigma * np.sqrt(np.diag(s))
    return w, s, w_t, sigma, r0, a_max


def campaign(w, s, w_t, sigma, r0, a_max, sensors):
    s_inv = np.linalg.inv(s)
    w_norm = np.linalg.norm(w, axis=0)
    wbar = (w / w_norm).T                      # row j: w̄_j
    sinv_wbar = wbar @ s_inv                   # row j: (S⁻¹ w̄_j)ᵀ
    q = np.einsum("jk,jk->j", wbar, sinv_wbar)
    w_rho = w_t @ w
    wrho_norm = np.linalg.norm(w_rho, axis=0)
    wrho_bar = (w_rho / wrho_norm).T
    totals = np.zeros(4, dtype=np.int64)
    rfre = []
    for i in range(sensors):
        for amp in np.linspace(-a_max[i], a_max[i], AMPLITUDES):
            a = amp / sigma[i]
            r = r0 + a * w[:, i]
            rho = r @ w_t.T
            r_norm = np.linalg.norm(r, axis=1)
            rho_norm2 = np.einsum("ij,ij->i", rho, rho)
            # Maha-Pr (eq 13-16): g = r̄ ∓ w̄_j, e² = r̄ᵀS⁻¹r̄ ∓ 2 w̄_jᵀS⁻¹r̄ + w̄_jᵀS⁻¹w̄_j.
            rbar = r / r_norm[:, None]
            quad = np.einsum("ij,jk,ik->i", rbar, s_inv, rbar)
            cross = rbar @ sinv_wbar.T
            e2 = quad[:, None] + q[None, :] - 2.0 * np.abs(cross)
            i_mp = np.argmin(e2, axis=1)
            # Maha-Tr (eq 32-34): ‖ρ̄ ∓ w̄_ρj‖² = 2 ∓ 2 t_j/‖ρ‖.
            t = rho @ wrho_bar.T
            e_mt = 2.0 - 2.0 * np.abs(t) / np.sqrt(rho_norm2)[:, None]
            i_mt = np.argmin(e_mt, axis=1)
            # RBE-Pr (eq 20-22): e_j² = ‖r‖² − (w̄_jᵀ r)².
            p = r @ wbar.T
            e_rp = np.sqrt(np.maximum(0.0, r_norm[:, None] ** 2 - p ** 2))
            i_rp = np.argmin(e_rp, axis=1)
            # RBE-Tr (eq 36-38).
            e_rt = np.sqrt(np.maximum(0.0, rho_norm2[:, None] - t ** 2))
            i_rt = np.argmin(e_rt, axis=1)
            estimates = [r[:, i], r[:, i], p[:, i] / w_norm[i], t[:, i] / wrho_norm[i]]
            for m, (iso, est) in enumerate(zip([i_mp, i_mt, i_rp, i_rt], estimates)):
                ok = iso == i
                totals[m] += ok.sum()
                rfre.append(100.0 * np.mean(np.abs((est[ok] * sigma[i] - amp) / amp))
                            if ok.any() else np.nan)
    return totals, rfre


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sensors", type=int, default=N)
    args = ap.parse_args()
    w, s, w_t, sigma, r0, a_max = problem()
    start = time.perf_counter()
    totals, _ = campaign(w, s, w_t, sigma, r0, a_max, args.sensors)
    elapsed = time.perf_counter() - start
    print(f"numpy {np.__version__}: {args.sensors} sensors x {AMPLITUDES} amplitudes x 4 methods "
          f"on {SAMPLES} samples in {elapsed:.2f} s "
          f"({elapsed * N / args.sensors:.2f} s scaled to {N} sensors)")
    print("correct isolations per method (maha-pr, maha-tr, rbe-pr, rbe-tr) =", totals.tolist())


if __name__ == "__main__":
    main()
