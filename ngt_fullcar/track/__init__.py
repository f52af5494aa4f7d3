"""Track excitation: ERRI B176 spectra, random-phase irregularities, Test Track 3 geometry.

Plain numpy/scipy. The Exudyn model uses ``build_excitation``::

    from ngt_fullcar.track import build_excitation
    exc = build_excitation(track, vehicle.wheelset_x, speed, duration, seed)
    z_left, z_right = exc.heights(t)        # (len(t), n_wheels) [m]
"""

from .excitation import GRID_MARGIN, Excitation, RailInputs, build_excitation, raised_cosine, rail_inputs
from .geometry import Layout, layout, straight, test_track_3
from .irregularities import (SYNTHESIS_LENGTH, RailIrregularities, rail_irregularities,
                             random_profile, synthesize)
from .psd import SpectrumBand, band_variance, erri_psd, german_psd, psd_unit, road_psd

__all__ = [
    "Excitation", "build_excitation", "GRID_MARGIN", "raised_cosine", "rail_inputs", "RailInputs",
    "Layout", "layout", "straight", "test_track_3",
    "synthesize", "random_profile", "rail_irregularities", "RailIrregularities",
    "SYNTHESIS_LENGTH",
    "erri_psd", "german_psd", "band_variance", "psd_unit", "road_psd", "SpectrumBand",
]
