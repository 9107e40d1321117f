"""The three rules of talus_h5md on small files written here with h5py in
talus's layout: padding rows (id -1) are dropped, the frame count is the
smallest of talus_flushed_frames and the datasets' frame counts, and file
locking is off once the module is imported.

    python test_talus_h5md.py DIR      (DIR: where the files go)
"""

import os
import sys

import talus_h5md
import h5py
import numpy as np


def write(path, frames, n, flushed=None, velocity_frames=None):
    """A dump of group 'all' with `frames` frames of `n` atoms in 3-D; in the
    last frame the last atom is padding (id -1, NaN position)."""
    with h5py.File(path, "w") as f:
        g = f.create_group("particles/all")
        g.create_group("box").attrs["dimension"] = 3
        steps = np.arange(frames) * 100
        pos = np.arange(frames * n * 3, dtype=float).reshape(frames, n, 3)
        ids = np.tile(np.arange(1, n + 1), (frames, 1))
        ids[-1, -1] = -1
        pos[-1, -1] = np.nan
        for name, value in (("position", pos), ("id", ids),
                            ("velocity", pos[:velocity_frames] if velocity_frames else pos)):
            e = g.create_group(name)
            e["step"] = steps[: len(value)]
            e["time"] = 0.01 * steps[: len(value)]
            e["value"] = value
        if flushed is not None:
            g.attrs[talus_h5md.FLUSHED_FRAMES] = flushed


def main():
    folder = sys.argv[1]
    assert os.environ["HDF5_USE_FILE_LOCKING"] == "FALSE"
    complete = os.path.join(folder, "complete.h5")
    write(complete, frames=3, n=4)
    with talus_h5md.Dump(complete) as d:
        assert d.frames == 3, d.frames
        assert d.positions(0).shape == (4, 3)
        last = d.positions(2)
        assert last.shape == (3, 3) and not np.isnan(last).any(), last
        assert list(d.ids(2)) == [1, 2, 3]
        assert list(d.times()) == [0.0, 1.0, 2.0]
    cut = os.path.join(folder, "flushed.h5")
    write(cut, frames=3, n=4, flushed=2)
    with talus_h5md.Dump(cut) as d:
        assert d.frames == 2, d.frames
        try:
            d.positions(2)
            raise AssertionError("frame 2 is not complete")
        except IndexError:
            pass
    short = os.path.join(folder, "short.h5")
    write(short, frames=3, n=4, flushed=3, velocity_frames=2)
    with talus_h5md.Dump(short) as d:
        assert d.frames == 2, d.frames
    lattice = np.array([[i, j, k] for i in range(4) for j in range(3) for k in range(5)]) * 0.01
    assert abs(talus_h5md.spacing(lattice, chunk=7) - 0.01) < 1e-15
    print("talus_h5md: the three rules hold")


if __name__ == "__main__":
    main()
