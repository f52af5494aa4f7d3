"""Linear analysis in plain numpy/scipy: quarter cars, the full car, modes, FRFs, rms.

Three modules along its three jobs, all re-exported here:

* ``ngt_fullcar.linear.lti``: the LTI machinery (``LinearSystem``, modes,
  frequency responses, state space and the exact zero-order-hold discretization);
* ``ngt_fullcar.linear.assembly``: the quarter cars, and ``assemble``, the
  linear interpreter of a vehicle description (``full_car`` for the NGT car);
* ``ngt_fullcar.linear.spectral``: transfer from track profiles, rms under track
  spectra, the quasi-linear FDA.

These models are the independent references for the Exudyn models: they are
assembled here from the same parameter sets (``ngt_fullcar.parameters``,
``ngt_fullcar.fda``) but with their own kinematics, so that eigenvalues and
frequency-domain rms can be compared with the time-domain results.

Conventions (docs/architecture.md)
-----------------------
* x forward, y left, z up; SI units.
* A car-body (or bogie-frame) point at (x, y) from the body centre moves
  vertically by ``z_point = z - x * theta + y * phi``: positive pitch ``theta``
  about +y lowers a point at +x (the nose), positive roll ``phi`` about +x lifts
  a point at +y (the left side).
* A wheel at position x_i along the car sees the track at s = s0 + v t + x_i, so a
  harmonic profile exp(j Omega s) reaches it with the phase factor
  exp(+j omega x_i / v), omega = Omega v, relative to the car-body centre.
* Crosslevel phi (rad): z_left = z_v + h phi, z_right = z_v - h phi, h = 0.75 m.
* Contact: the force on the wheel is k (r + z_rail - z_wheel) (+ c d/dt of it):
  the irregularity r lifts the wheel relative to the rail.
* FDA: z_pi and z_c absolute; c_fda acts on v_rel = z_pi' - z_c'.

Everything is written as ``M q'' + C(omega) q' + K q = (B_u + j w B_v - w^2 B_a) u``
for the rail inputs u; the frequency-dependent part of C is ``c_fda(omega) D_fda``.
Gravity is not in these equations (they are about the static equilibrium); the
static check uses ``LinearSystem.gravity`` separately. Gravity on the FDA fluid
and plunger is neglected, as in the study.
"""

from __future__ import annotations

from .lti import (CFda, LinearSystem, LowRankResponse, Modes, Output, damped_modes,
                  eliminate_dof, energy_shares, frequency_response, modal_analysis,
                  output_response, outputs_response, state_space, static_deflection, zoh)
from .assembly import (QUARTER_CARS, RailQuarterCar, RoadQuarterCar, assemble, full_car,
                       manchester_benchmark_1_quarter, ngt_quarter_car, quarter_car_data,
                       rail_quarter_car, rail_quarter_car_track, road_car, road_quarter_car)
from .spectral import (HarmonicResult, band_variances, c_fda_law, equivalent_damping,
                       fullcar_floor_rms, fullcar_quasi_linear, profile_inputs,
                       profile_transfer, quasi_linear_harmonic, rms_from_psd)

__all__ = ["CFda", "HarmonicResult", "LinearSystem", "LowRankResponse", "Modes", "Output",
           "QUARTER_CARS", "RailQuarterCar", "RoadQuarterCar", "assemble", "band_variances",
           "c_fda_law", "damped_modes", "eliminate_dof", "energy_shares", "equivalent_damping",
           "frequency_response", "full_car", "fullcar_floor_rms", "fullcar_quasi_linear",
           "manchester_benchmark_1_quarter", "modal_analysis", "ngt_quarter_car",
           "output_response", "outputs_response", "profile_inputs", "profile_transfer",
           "quarter_car_data", "quasi_linear_harmonic", "rail_quarter_car",
           "rail_quarter_car_track", "rms_from_psd", "road_car", "road_quarter_car",
           "state_space", "static_deflection", "zoh"]
