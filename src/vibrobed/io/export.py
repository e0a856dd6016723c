"""Exports that OVITO (and ASE, HOOMD tools) open: extended XYZ and, if installed, GSD."""

from __future__ import annotations

import os

import numpy as np

from vibrobed.io.h5md import H5MDReader

__all__ = ["write_xyz", "write_gsd", "frame_indices", "export"]


def frame_indices(n_frames: int, frames=None, name: str = "frames") -> list[int]:
    """Normalise a frame selection (None = all, an int, or a sequence; negatives from the end).

    `name` is the caller's parameter, for the error message."""
    if n_frames == 0:
        raise ValueError(f"{name}: the file holds no frames")
    if frames is None:
        return list(range(n_frames))
    sel = [frames] if np.isscalar(frames) else list(frames)
    out = []
    for i in sel:
        i = int(i)
        if not -n_frames <= i < n_frames:
            raise ValueError(f"{name}: index {i} out of range for {n_frames} frames (allowed {-n_frames} .. {n_frames - 1})")
        out.append(i % n_frames)
    return out


def _cell(reader: H5MDReader, frames: list[int]) -> tuple[float, float, float]:
    """(width, y origin, height) of a cell holding every selected frame."""
    width, height = (float(x) for x in reader.edges)
    if reader.kind == "box" and np.isfinite(height):
        return width, 0.0, height
    r = float(np.max(reader.radius))
    lo, hi = np.inf, -np.inf
    for i in frames:
        f = reader.frame(i)
        y = f.position[:, 1]
        lo = min(lo, float(np.min(y)) - r, f.floor_y if f.floor_y is not None else 0.0)
        hi = max(hi, float(np.max(y)) + r)
    if np.isfinite(height):
        hi = max(hi, height)
    return width, lo, hi - lo


def write_xyz(h5path, out, frames=None, species: str = "A") -> int:
    """Write frames of an H5MD file as extended XYZ; returns the number of frames written.

    One block per frame: the disk count, then a comment line with
    Lattice (3 x 3 cell, z extent 1), Origin, Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1,
    Time, Step and pbc; z = 0 for every disk. x is wrapped into [0, width).
    `species` names the particle type (OVITO takes any name; ASE needs an element symbol).
    """
    if not species or any(c.isspace() for c in species):
        raise ValueError(f"species: need a non-empty name without spaces, got {species!r}")
    with H5MDReader(h5path) as r:
        idx = frame_indices(r.n_frames, frames)
        width, y0, height = _cell(r, idx)
        radius = r.radius
        pbc = "T T F" if r.kind == "box" else "T F F"
        lattice = f"{width!r} 0.0 0.0 0.0 {height!r} 0.0 0.0 0.0 1.0"
        with open(out, "w", encoding="ascii") as fh:
            for i in idx:
                f = r.frame(i)
                n = f.position.shape[0]
                fh.write(f"{n}\n")
                fh.write(
                    f'Lattice="{lattice}" Origin="0.0 {y0!r} -0.5" '
                    "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 "
                    f'Time={f.time!r} Step={f.step} pbc="{pbc}"\n'
                )
                x = np.mod(f.position[:, 0], width)
                rows = np.column_stack([x, f.position[:, 1], np.zeros(n), f.velocity, np.zeros(n), radius])
                # repr round-trips every float64 exactly
                fh.writelines(species + " " + " ".join(repr(float(v)) for v in row) + "\n" for row in rows)
        return len(idx)


def write_gsd(h5path, out, frames=None) -> int:
    """Write frames as a HOOMD GSD trajectory (needs the optional `gsd` package).

    GSD boxes are centred on the origin: positions are shifted by the cell centre; the box is
    2D (Lz = 0), the diameter is 2 r and the simulated time goes to log/vibrobed/time.
    """
    try:
        import gsd.hoomd  # optional dependency
    except ImportError as exc:
        raise RuntimeError("GSD export needs the optional 'gsd' package: pip install gsd") from exc
    with H5MDReader(h5path) as r:
        idx = frame_indices(r.n_frames, frames)
        width, y0, height = _cell(r, idx)
        radius = r.radius
        with gsd.hoomd.open(os.fspath(out), mode="w") as traj:
            for i in idx:
                f = r.frame(i)
                n = f.position.shape[0]
                snap = gsd.hoomd.Frame()
                snap.configuration.step = int(f.step)
                snap.configuration.dimensions = 2
                snap.configuration.box = [width, height, 0.0, 0.0, 0.0, 0.0]
                snap.particles.N = n
                snap.particles.types = ["A"]
                snap.particles.typeid = np.zeros(n, dtype=np.uint32)
                pos = np.zeros((n, 3), dtype=np.float32)
                pos[:, 0] = np.mod(f.position[:, 0], width) - width / 2
                pos[:, 1] = f.position[:, 1] - (y0 + height / 2)
                vel = np.zeros((n, 3), dtype=np.float32)
                vel[:, :2] = f.velocity
                snap.particles.position = pos
                snap.particles.velocity = vel
                snap.particles.diameter = (2 * radius).astype(np.float32)
                snap.log["vibrobed/time"] = np.array([f.time])
                traj.append(snap)
        return len(idx)


def export(h5path, out, frames=None) -> int:
    """Export by file extension: .xyz / .extxyz (extended XYZ) or .gsd."""
    ext = os.path.splitext(os.fspath(out))[1].lower()
    if ext in (".xyz", ".extxyz"):
        return write_xyz(h5path, out, frames)
    if ext == ".gsd":
        return write_gsd(h5path, out, frames)
    raise ValueError(f"out: unknown export format {ext!r}; use .xyz, .extxyz or .gsd")
