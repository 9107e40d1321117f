"""The deposit profile h(x) of one frame of a talus H5MD dump (default: the
last complete frame), drawn with matplotlib.

    python deposit_profile.py DUMP.h5 OUT.png [--group G] [--frame N] [--bin W]

x is cut into columns of width W from x = 0 (default: the particle
spacing, the median nearest-neighbour distance in frame 0); h of a column
is the highest particle centre in it above z = 0 (y in 2-D). Prints one JSON
line: frame, time_s, bin_m, max_height_m, x_of_max_m.
"""

import argparse
import json

import talus_h5md  # first: sets HDF5_USE_FILE_LOCKING before h5py loads
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def profile(x, up, width):
    """Column centres and heights (the highest `up` of each non-empty column
    of width `width` from x = 0)."""
    column = np.floor(x / width).astype(int)
    columns = np.unique(column)
    heights = np.array([up[column == c].max() for c in columns])
    return (columns + 0.5) * width, heights


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dump")
    ap.add_argument("out", help="figure file (.png, .pdf, .svg)")
    ap.add_argument("--group")
    ap.add_argument("--frame", type=int, help="frame number from 0 (default: the last)")
    ap.add_argument("--bin", type=float, help="column width, m (default: the spacing)")
    a = ap.parse_args()
    with talus_h5md.Dump(a.dump, a.group) as d:
        frame = d.frames - 1 if a.frame is None else a.frame
        width = a.bin or talus_h5md.spacing(d.positions(0))
        pos = d.positions(frame)
        time = float(d.times()[frame])
        up = talus_h5md.up_axis(d.dimension)
    xc, h = profile(pos[:, 0], pos[:, up], width)
    top = int(np.argmax(h))
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(xc, h, "o-", ms=3, label=f"frame {frame}, t = {time:.3g} s")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("h (m)")
    ax.set_title(f"Deposit profile, columns of {width:.3g} m")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)
    print(json.dumps({"frame": frame, "time_s": time, "bin_m": width,
                      "max_height_m": float(h[top]), "x_of_max_m": float(xc[top])}))


if __name__ == "__main__":
    main()
