#!/usr/bin/env python3
"""Model of talus's parallel efficiency on many ranks (issue 4, docs/performance.md).

The model takes the measured cost of one particle-step on one core and the
measured halo traffic of the step, and predicts the time of one step on P
ranks for a uniform block of N particles cut into P cubic sub-boxes:

    t(P) = c N/P + c_h H                          compute (perfectly divided)
                                                  plus the per-atom work on the
                                                  H halo atoms (c_h = f c)
         + sum over forward rounds r of 6 swaps x (L + b_r n_face / B)
         + allreduces x 2 log2(P) L               (dt and rebuild decisions)

with c the measured seconds per particle-step of one core, n_face the halo
atoms a swap carries (a slab of the cutoff's thickness on one face, edges and
corners included through the staged swaps), b_r the bytes per halo atom of
round r, L the network latency and B the bandwidth per rank. Efficiency is
t(1)/(P t(P)). Everything uniform: no load imbalance (a collapse needs `fix
balance`), no overlap of communication with computation (talus does not
overlap), halo exchange as in talus (6 blocking sendrecv per round).

Usage: benches/parallel_model.py [--c SECONDS] [--latency S] [--bandwidth B/S]
"""
import argparse
import math

# Forward rounds of one step of pair sph/granular with walls (src/run/engine.rs,
# src/styles/pair/sph_granular.rs `forward_after`, src/comm/pack.rs): doubles
# per halo atom in each round.
ROUNDS = {
    "x v vest": 9,
    "rho_sum": 1,
    "rho": 1,
    "stress pressure": 10,
}
ALLREDUCES_PER_STEP = 2  # adaptive dt (min) and the rebuild decision (or)
CUTOFF_SPACINGS = 2.4 + 0.3  # support 2h = 2.4 dx plus the skin 0.3 dx


def halo_atoms(n_side: float, r: float) -> tuple[float, float]:
    """(halo atoms in all, atoms of the largest swap) of a cube of n_side^3
    particles with a halo r spacings thick."""
    total = (n_side + 2 * r) ** 3 - n_side**3
    # the z swaps carry the full (n + 2r)^2 face including earlier stages' halos
    face = (n_side + 2 * r) ** 2 * r
    return total, face


def step_time(n: float, p: int, c: float, lat: float, bw: float, halo_fraction: float) -> dict:
    local = n / p
    side = local ** (1.0 / 3.0)
    total, face = halo_atoms(side, CUTOFF_SPACINGS)
    compute = c * local + halo_fraction * c * total
    comm = 0.0
    if p > 1:
        for doubles in ROUNDS.values():
            comm += 6 * (lat + doubles * 8 * face / bw)
        comm += ALLREDUCES_PER_STEP * 2 * math.log2(p) * lat
    return {"local": local, "halo": total, "face": face, "compute": compute, "comm": comm}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--c", type=float, default=2.2e-6, help="s per particle-step, one core")
    ap.add_argument("--latency", type=float, default=2e-6, help="network latency, s")
    ap.add_argument("--bandwidth", type=float, default=5e9, help="bytes/s per rank")
    ap.add_argument("--halo-cost", type=float, default=0.1,
                    help="cost of a halo atom relative to an owned one (f)")
    a = ap.parse_args()
    print(f"c = {a.c:.3g} s/particle-step, halo cost {a.halo_cost} c, "
          f"latency {a.latency:.3g} s, bandwidth {a.bandwidth:.3g} B/s")
    print("| particles | ranks | particles/rank | halo/rank | halo bytes/step/rank | compute ms | comm ms | efficiency |")
    print("|---|---|---|---|---|---|---|---|")
    for n in (1e7, 1e9):
        t1 = step_time(n, 1, a.c, a.latency, a.bandwidth, a.halo_cost)
        for p in (64, 512, 4096):
            t = step_time(n, p, a.c, a.latency, a.bandwidth, a.halo_cost)
            eff = (t1["compute"] + t1["comm"]) / (p * (t["compute"] + t["comm"]))
            halo_bytes = t["halo"] * 8 * sum(ROUNDS.values())
            print(f"| {n:.0e} | {p} | {t['local']:,.0f} | {t['halo']:,.0f} | "
                  f"{halo_bytes / 1e6:.2f} MB | {t['compute'] * 1e3:.3f} | "
                  f"{t['comm'] * 1e3:.3f} | {eff * 100:.1f} % |")


if __name__ == "__main__":
    main()
