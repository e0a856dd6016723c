"""Output of vibrobed runs: H5MD 1.1 files, OVITO-readable exports, pictures."""

from vibrobed.io.h5md import BOUNDARIES, Frame, H5MDReader, H5MDWriter, read_h5md

__all__ = ["H5MDWriter", "H5MDReader", "Frame", "read_h5md", "BOUNDARIES"]
