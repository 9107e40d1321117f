"""Reading a talus H5MD dump (`dump h5md`) with h5py and numpy.

The layout is that of src/output/h5md.rs: /particles/<group>/ holds
`position`, optionally `velocity`, `force`, `image`, `species`, `id` and
extra per-atom fields, each with `step` [F], `time` [F] and `value`
[F][N]..., plus `box` with `dimension` and `edges`. Three rules make a
reader correct:

1. Rows whose `id` is negative are padding (atoms that no longer exist in
   that frame: `id` -1, NaN coordinates); keep the rows with `id >= 0`.
2. The number of complete frames is the smallest of the group's attribute
   `talus_flushed_frames` (when present) and the frame counts of
   `position/step` and of every `value` dataset: a frame being written, or
   cut by a crash, is longer in some datasets than in others.
3. While talus still writes the file, HDF5's file locking keeps other
   processes out unless HDF5_USE_FILE_LOCKING=FALSE is set before h5py is
   imported. This module sets it (unless it is set already), so import it
   before anything that imports h5py.

    from talus_h5md import Dump
    with Dump("collapse.h5") as d:
        x = d.positions(d.frames - 1)      # [n][D] array of the last frame
"""

import os
import sys
import warnings

if "h5py" in sys.modules and "HDF5_USE_FILE_LOCKING" not in os.environ:
    warnings.warn("h5py was imported before talus_h5md: HDF5_USE_FILE_LOCKING=FALSE "
                  "does not apply, and a dump that talus is writing cannot be opened")
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import h5py  # noqa: E402 (after the environment variable, on purpose)
import numpy as np  # noqa: E402

FLUSHED_FRAMES = "talus_flushed_frames"


def frame_count(group):
    """Rule 2: the complete frames of particle group `group` (an h5py Group)."""
    counts = [group["position/step"].shape[0]]
    elements = [obj for obj in group.values() if isinstance(obj, h5py.Group)]
    if "box" in group:
        elements += [obj for obj in group["box"].values() if isinstance(obj, h5py.Group)]
    counts += [e["value"].shape[0] for e in elements if "value" in e and "step" in e]
    if FLUSHED_FRAMES in group.attrs:
        counts.append(int(group.attrs[FLUSHED_FRAMES]))
    return min(counts)


class Dump:
    """One particle group of an H5MD dump, read frame by frame."""

    def __init__(self, path, group=None):
        self.path = path
        self.file = h5py.File(path, "r")
        particles = self.file["particles"]
        if group is None:
            names = list(particles)
            if len(names) != 1:
                raise ValueError(f"{path} has the particle groups {names}: name one")
            group = names[0]
        if group not in particles:
            raise ValueError(f"{path} has no particle group '{group}' (it has {list(particles)})")
        self.group_name = group
        self.group = particles[group]
        self.dimension = int(self.group["box"].attrs["dimension"])
        self.frames = frame_count(self.group)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.file.close()

    def times(self):
        """Time of every complete frame, s."""
        return self.group["position/time"][: self.frames]

    def steps(self):
        """Step of every complete frame."""
        return self.group["position/step"][: self.frames]

    def existing(self, frame):
        """Rule 1: the mask of the rows of `frame` that are atoms (`id >= 0`)."""
        return self.group["id/value"][frame] >= 0

    def element(self, name, frame):
        """Element `name` (position, velocity, species, ...) of the atoms of `frame`."""
        if not 0 <= frame < self.frames:
            raise IndexError(f"frame {frame} is not among the {self.frames} complete frames")
        return self.group[f"{name}/value"][frame][self.existing(frame)]

    def positions(self, frame):
        """Positions [n][D] of the atoms of `frame`, m."""
        return self.element("position", frame)

    def ids(self, frame):
        """Ids of the atoms of `frame`."""
        return self.element("id", frame)


def up_axis(dimension):
    """The vertical coordinate: z in 3-D, y in 2-D (as `talus analyze`)."""
    return dimension - 1


def spacing(points, chunk=1024):
    """Median nearest-neighbour distance of `points` [n][D] (the particle
    spacing dx of a lattice), in blocks of `chunk` rows to bound memory."""
    nearest = []
    for start in range(0, len(points), chunk):
        block = points[start:start + chunk]
        d2 = ((block[:, None, :] - points[None, :, :]) ** 2).sum(axis=2)
        d2[np.arange(len(block)), np.arange(start, start + len(block))] = np.inf
        nearest.append(np.sqrt(d2.min(axis=1)))
    return float(np.median(np.concatenate(nearest)))
