"""The front position of a flow against time, from every complete frame of a
talus H5MD dump, drawn with matplotlib.

    python front_history.py DUMP.h5 OUT.png [--group G]

The front of a frame is the largest x of its atoms (every atom: a grain
flung ahead counts; `talus analyze deposit` reports the same number of the
last frame as extent_runout_m). Prints one JSON line: frames, times_s,
front_m, final_front_m.
"""

import argparse
import json

import talus_h5md  # first: sets HDF5_USE_FILE_LOCKING before h5py loads
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dump")
    ap.add_argument("out", help="figure file (.png, .pdf, .svg)")
    ap.add_argument("--group")
    a = ap.parse_args()
    with talus_h5md.Dump(a.dump, a.group) as d:
        times = [float(t) for t in d.times()]
        front = [float(d.positions(k)[:, 0].max()) for k in range(d.frames)]
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(times, front, "o-", ms=3)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("front x_f (m)")
    ax.set_title("Front position")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)
    print(json.dumps({"frames": len(times), "times_s": times, "front_m": front,
                      "final_front_m": front[-1]}))


if __name__ == "__main__":
    main()
