"""Analysis of bed simulation data: profiles, temperature, block errors, the run summary.

Everything works on plain numpy arrays (heights in the caller's coordinate; the bed uses
z = y - sigma/2), so it can be tested on synthetic data with known answers.
"""

from vibrobed.analysis.bed import (
    OPTIONAL_COUNTERS,
    REQUIRED_COUNTERS,
    BedAccumulator,
    cpp_normalisation,
    default_z_edges,
    engine_counters,
    rest_height,
)
from vibrobed.analysis.blocking import BlockingResult, block_average, blocking_levels, flyvbjerg_petersen
from vibrobed.analysis.observables import bed_energy, centre_of_mass, temperature, temperature_components
from vibrobed.analysis.profiles import (
    area_fraction_profile,
    centre_area_fraction_profile,
    disk_area_in_bins,
    segment_area_below,
    temperature_from_moments,
    temperature_profile,
    velocity_moments_in_bins,
)

__all__ = [
    "BedAccumulator",
    "REQUIRED_COUNTERS",
    "OPTIONAL_COUNTERS",
    "rest_height",
    "cpp_normalisation",
    "default_z_edges",
    "engine_counters",
    "block_average",
    "blocking_levels",
    "flyvbjerg_petersen",
    "BlockingResult",
    "temperature",
    "temperature_components",
    "centre_of_mass",
    "bed_energy",
    "area_fraction_profile",
    "centre_area_fraction_profile",
    "disk_area_in_bins",
    "segment_area_below",
    "temperature_profile",
    "temperature_from_moments",
    "velocity_moments_in_bins",
]
