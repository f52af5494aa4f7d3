"""Parameters of the vehicle, the track model, the excitation and the run.

Every value the package uses lives here, as a frozen dataclass in SI units, with
its source or the assumption behind it in the field's docstring (the ``#:``
comment above it). Users override values from TOML files; unknown keys are
rejected with a suggestion.

Sources
-------
[REF]   docs/study.md, our summary of the study (KTH/DLR 2016).
[T4.10] the study's Table 4.10, one quarter of the NGT leading car.
[T4.4]  the study's Table 4.4, track model B (Chaar and Berg, 2006).
[GD]    Garg and Dukkipati, Dynamics of Railway Vehicle Systems, 1984:
        Hertz constant G = 3.86e-8 R^-0.115 m/N^(2/3).
[IW]    Iwnicki, The Manchester Benchmarks for Rail Vehicle Simulation,
        Vehicle System Dynamics 30 (1998); Table 4.3 of the study.
[A]     stated assumption (no published value); see the rationale given.
[HD]    F. Huo, H. Dai, Formulation of a Linearized Model for Vehicle-Track Interactions,
        Shock and Vibration 2019, art. 2015465, Table 1 (a high-speed car of Southwest
        Jiaotong University's traction-power laboratory): primary and secondary lateral
        and longitudinal stiffness, secondary lateral damping.
[YD]    Numerical Investigation into the Critical Speed and Frequency of the Hunting
        Motion in Railway Vehicle System, Mathematical Problems in Engineering 2019, art.
        7163732, Table 2 (a high-speed car): the yaw damper (series stiffness 10 MN/m,
        300 kN s/m below blow-off, at a lateral semi-spacing of 1.35 m).
[C6]    Performance Analysis of Prefabricated Steel-Spring Floating-Slab Track ...,
        Advances in Civil Engineering 2020, art. 4515319, Table 1 (CRH6 EMU): heights of
        the bogie-frame centre of mass, the air-spring seats and the axle-box node.
[MB]    The Manchester benchmark vehicle 1 (Iwnicki 1998) as given in public models:
        github wangjianbin123/OpenVSD, openvsdDlg.cpp (df7f0e01; the only public 3-D set,
        it does not name the benchmark), github DanielCanteroNTNU/TTB-2D,
        TrainProp_Manchester_BenchMark.m (2b414dd1; vertical, cites Iwnicki 1998) and
        github riccardoferrara/trains (320dc5cc; vertical half vehicle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path

from . import reference
from .constants import KMH
from .errors import ParameterError
from .fda import FDAParams, yaw_presets
from .paramtools import (Params, check, check_choice, check_finite, check_nonnegative,
                         check_positive, read_toml)

_Q = reference.NGT_QUARTER   # Table 4.10, one quarter of the car
_TB = reference.TRACK_MODEL_B


# --------------------------------------------------------------------------
# vehicle
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class VehicleParams(Params):
    """The NGT leading car: car body on two bogies, each with two wheelsets.

    Masses and suspension come from [T4.10] (one quarter of the car), multiplied
    out as the issue describes. Geometry and inertias are not published; each is
    a stated assumption [A] with its rationale. Units are SI.
    """

    name: str = "NGT leading car"
    #: car-body mass [kg]; 4 x 12000 kg from [T4.10]
    m_carbody: float = 4 * _Q["m_c"]
    #: car-body roll inertia about its centre of mass [kg m^2]; [A] uniform box
    #: 2.9 m wide, 4.3 m high (double-deck): m (w^2 + h^2) / 12
    i_carbody_roll: float = 4 * _Q["m_c"] * (2.9**2 + 4.3**2) / 12.0
    #: car-body pitch inertia [kg m^2]; [A] uniform beam of length 26.0 m: m L^2 / 12
    i_carbody_pitch: float = 4 * _Q["m_c"] * 26.0**2 / 12.0
    #: car-body length [m]; [A] 26 m, typical of double-deck high-speed end cars
    #: (TGV Duplex power-car adjacent trailers 21.8 m, ICE 3 end car 25.7 m)
    carbody_length: float = 26.0
    #: bogie pivot semi-distance a [m] (front pivot at +a); [A] 2a = 19 m, as in
    #: the Manchester benchmark vehicle [IW] and close to ICE 3 (17.4 m)
    bogie_semi_distance: float = 9.5
    #: bogie-frame mass [kg]; 2 x 2694 kg from [T4.10]
    m_bogie: float = 2 * _Q["m_b"]
    #: bogie-frame roll inertia [kg m^2]; [A] frame of 5388 kg, about 2.2 m x 0.6 m
    #: cross-section: m (2.2^2 + 0.6^2) / 12 = 5388 x 5.2 / 12 (exact in decimals)
    i_bogie_roll: float = 2334.8
    #: bogie-frame pitch inertia [kg m^2]; [A] frame of about 3.4 m x 0.6 m:
    #: m (3.4^2 + 0.6^2) / 12 = 5388 x 11.92 / 12
    i_bogie_pitch: float = 5352.08
    #: bogie wheelbase semi-distance [m] (wheelsets at +-this from the pivot);
    #: [A] 2.5 m wheelbase, the usual value of high-speed bogies (ICE 3 SF 500)
    wheelbase_semi: float = 1.25
    #: wheelset mass [kg]; 916 kg per wheel pair from [T4.10]
    m_wheelset: float = _Q["m_w"]
    #: wheelset roll inertia [kg m^2]; [A] about 0.5 m_ws (1.0 m)^2, typical of
    #: 1435 mm gauge wheelsets (Manchester benchmark: 1120 for 1813 kg)
    i_wheelset_roll: float = _Q["m_w"] * 0.5
    #: nominal wheel rolling radius [m]; [A] 0.46 m (920 mm new wheels)
    wheel_radius: float = 0.46
    #: wheel-rail contact point lateral semi-distance [m]; docs/study.md: +-0.75 m
    contact_semi_width: float = 0.75
    #: primary spring lateral semi-distance [m]; [A] 1.0 m (axle boxes outside the wheels)
    primary_semi_width: float = 1.0
    #: secondary spring lateral semi-distance [m]; [A] 1.0 m (air springs under the sole bar)
    secondary_semi_width: float = 1.0
    #: primary vertical stiffness per wheel [N/m]; 4e6 N/m per quarter [T4.10],
    #: shared by the two wheels of that quarter
    k_primary: float = _Q["k_p"] / 2
    #: primary vertical damping per wheel [N s/m]; 1.24e5 per quarter [T4.10], halved
    c_primary: float = _Q["c_p"] / 2
    #: secondary vertical stiffness at each of the four points [N/m]; [T4.10]
    k_secondary: float = _Q["k_s"]
    #: secondary vertical damping at each of the four points [N s/m]; [T4.10]
    c_secondary: float = _Q["c_s"]
    #: car-body centre of mass height above the secondary springs [m]; [A]. Enters
    #: only the floor-point geometry, since lateral motion is held.
    floor_height: float = 0.0

    def validate(self) -> None:
        for f in fields(self):
            if f.name == "name":
                continue
            v = getattr(self, f.name)
            if f.name == "floor_height":
                check_finite(f.name, v)
            else:
                check_positive(f.name, v)
        check(self.bogie_semi_distance < self.carbody_length / 2, "bogie_semi_distance",
               self.bogie_semi_distance, f"< carbody_length/2 = {self.carbody_length / 2}")
        check(self.wheelbase_semi < self.bogie_semi_distance, "wheelbase_semi",
               self.wheelbase_semi, f"< bogie_semi_distance = {self.bogie_semi_distance}")

    # derived quantities ---------------------------------------------------
    @property
    def total_mass(self) -> float:
        """Mass of the whole vehicle [kg]."""
        return self.m_carbody + 2 * self.m_bogie + 4 * self.m_wheelset

    @property
    def wheelset_x(self) -> tuple[float, float, float, float]:
        """Wheelset positions along the car, from the car-body centre, forward positive [m]."""
        a, b = self.bogie_semi_distance, self.wheelbase_semi
        return (a + b, a - b, -a + b, -a - b)


# --------------------------------------------------------------------------
# the car in 3-D: lateral and longitudinal suspension, heights, wheel-rail contact
# --------------------------------------------------------------------------

#: the interpretations of the car: the study's vertical model, or the car in 3-D
MODELS = ("vertical", "3d")
#: the yaw dampers per side: conventional, the yaw FDA instead, or both in parallel
YAW_DAMPERS = ("conventional", "fda", "fda+conventional")
#: the lateral secondary dampers per side (as YAW_DAMPERS)
LATERAL_DAMPERS = YAW_DAMPERS


@dataclass(frozen=True)
class LateralParams(Params):
    """What the car in 3-D adds to ``VehicleParams`` (``--model 3d``).

    No lateral data of the NGT car are published. The defaults are a composite of
    sourced values of 300-400 km/h cars ([HD], [YD], [C6]) and stated assumptions [A],
    each named below. Heights are above the rail top; stiffness and damping per axle box
    (primary), per side of a bogie (secondary, yaw dampers).
    """

    #: "vertical" (the study's model) or "3d"
    model: str = "vertical"
    #: car-body centre of mass [m]; [A] 1.9 m: a double-deck body sits about 0.1-0.2 m
    #: higher than single-deck ones (1.71 m in [C6], 1.8 m in [MB])
    z_carbody: float = 1.9
    #: bogie-frame centre of mass [m]; 0.6 m: [MB] 0.6 m, [C6] 0.5 m, [YD] 0.148 m above the axle
    z_bogie: float = 0.6
    #: secondary spring seat on the bogie frame [m]; [C6] air spring lower surface 0.633 m
    z_secondary_bottom: float = 0.633
    #: secondary spring seat on the car body [m]; [C6] air spring upper surface 0.884 m
    z_secondary_top: float = 0.884
    #: where the secondary's lateral and longitudinal stiffness and the lateral damper
    #: act [m]; [A] half way between the seats (the air spring's shear centre)
    z_secondary_lateral: float = 0.7585
    #: primary spring seat on the bogie frame [m]; [C6] primary spring upper seat 0.876 m
    z_primary_top: float = 0.876
    #: where the primary's longitudinal and lateral stiffness act [m]; None: the axle
    #: (the axle-box node of [C6] at 0.46 m, the wheel radius)
    z_primary_lateral: float | None = None
    #: floor accelerometers [m]; [A] 1.0 m, the lower deck of a double-deck car between
    #: the bogies (TGV Duplex about 0.9 m)
    z_floor: float = 1.0
    #: car-body yaw inertia [kg m^2]; [A] the pitch inertia of VehicleParams (a long car
    #: body: I_z = I_y as in [MB]); None takes it
    i_carbody_yaw: float | None = None
    #: bogie-frame yaw inertia [kg m^2]; [A] frame of 3.4 m x 2.2 m, as the roll and pitch
    #: inertias of VehicleParams: m (3.4^2 + 2.2^2) / 12 = 5388 x 16.4 / 12
    i_bogie_yaw: float = 7363.6
    #: wheelset yaw inertia [kg m^2]; [A] equal to the roll inertia of VehicleParams
    #: (0.5 m_w; [HD] 990 kg m^2 for 2200 kg, [C6] 950 for 1935 kg)
    i_wheelset_yaw: float = _Q["m_w"] * 0.5
    #: primary longitudinal stiffness per axle box [N/m]; [HD] 11.68 MN/m
    k_px: float = 11.68e6
    #: primary lateral stiffness per axle box [N/m]; [HD] 7.40 MN/m
    k_py: float = 7.40e6
    #: primary longitudinal damping per axle box [N s/m]; [A] none
    c_px: float = 0.0
    #: primary lateral damping per axle box [N s/m]; [A] none
    c_py: float = 0.0
    #: secondary longitudinal stiffness per side [N/m]; [HD] 0.179 MN/m
    k_sx: float = 0.179e6
    #: secondary lateral stiffness per side [N/m]; [HD] 0.179 MN/m
    k_sy: float = 0.179e6
    #: secondary longitudinal damping per side [N s/m]; [A] none
    c_sx: float = 0.0
    #: secondary lateral damper per side [N s/m]; [HD] 54.8 kN s/m
    c_sy: float = 54.8e3
    #: anti-roll bar per bogie [N m/rad]; [A] 1.5 MN m/rad, twice the air springs' own roll
    #: stiffness (2 k_s b_s^2 = 0.71 MN m/rad): high-speed cars keep the roll low
    k_arb: float = 1.5e6
    #: yaw damping per side, all dampers of that side together [N s/m]; [YD] 300 kN s/m
    #: per damper (its slope below the blow-off; the linear damper has none), one per side:
    #: it keeps the car stable to 440 km/h at every conicity of 0.05-0.4
    #: (results/lateral/stability.md), so the second damper of 350+ km/h bogies is not needed
    c_yd: float = 300e3
    #: yaw dampers' series (rubber joint) stiffness per side [N/m]; [YD] 10 MN/m per damper
    k_yd: float = 10e6
    #: moving mass between the series stiffness and the damper, per side [kg]; [A] 5 kg
    #: per damper (piston rod and eye)
    m_yd: float = 5.0
    #: yaw dampers per side [-] (c_yd, k_yd and m_yd are their sums)
    n_yd: int = 1
    #: lateral semi-spacing of the yaw dampers [m]; [YD] 1.35 m
    yaw_damper_semi_width: float = 1.35
    #: height of the yaw dampers [m]; [A] the secondary lateral seat
    z_yaw_damper: float = 0.7585
    #: the yaw damper per side, one of YAW_DAMPERS: the conventional damper, the yaw FDA
    #: (``[yaw_fda]``) in its place, or both in parallel (docs/model/yaw_fda.md)
    yaw_damper: str = "conventional"
    #: the lateral secondary damper per side, one of LATERAL_DAMPERS: the conventional
    #: damper (c_sy), the lateral FDA (``[lateral_fda]``) in its place, or both
    lateral_damper: str = "conventional"
    #: stroke amplitude at which the linear model takes the yaw and lateral FDAs' quadratic
    #: loss as equivalent damping 8/(3 pi) C_q omega X [m]; [A] 1 mm: about 0.7 mrad of
    #: bogie yaw at the yaw damper's 1.35 m, the onset of a hunting limit cycle
    fda_linear_amplitude: float = 1.0e-3
    #: the frequency of that linearization [Hz]; [A] 5 Hz, the bogie's hunting frequency
    #: near the critical speed (4.5-7 Hz in results/lateral/stability.md)
    fda_linear_frequency: float = 5.0
    #: lateral clearance of the secondary bump stop [m]; [A] 40 mm
    bump_stop_gap: float = 0.04
    #: bump-stop stiffness beyond the clearance [N/m]; [A] 2 MN/m
    k_bump_stop: float = 2.0e6

    def validate(self) -> None:
        check_choice("model", self.model, MODELS)
        for name in ("z_carbody", "z_bogie", "z_secondary_bottom", "z_secondary_top",
                     "z_secondary_lateral", "z_primary_top", "z_floor", "z_yaw_damper"):
            check_positive(name, getattr(self, name))
            check(getattr(self, name) <= 6.0, name, getattr(self, name), "<= 6 m above the rail")
        check(self.z_secondary_bottom < self.z_secondary_top, "z_secondary_bottom",
              self.z_secondary_bottom, f"< z_secondary_top = {self.z_secondary_top}")
        if self.i_carbody_yaw is not None:
            check_positive("i_carbody_yaw", self.i_carbody_yaw)
        if self.z_primary_lateral is not None:
            check_positive("z_primary_lateral", self.z_primary_lateral)
        for name in ("i_bogie_yaw", "i_wheelset_yaw", "k_px", "k_py", "k_sx", "k_sy",
                     "yaw_damper_semi_width"):
            check_positive(name, getattr(self, name))
        for name in ("c_px", "c_py", "c_sx", "c_sy", "k_arb", "c_yd", "k_yd", "m_yd",
                     "bump_stop_gap", "k_bump_stop"):
            check_nonnegative(name, getattr(self, name))
        check(isinstance(self.n_yd, int) and 0 <= self.n_yd <= 4, "n_yd", self.n_yd,
              "an integer in [0, 4]")
        check_choice("yaw_damper", self.yaw_damper, YAW_DAMPERS)
        check_choice("lateral_damper", self.lateral_damper, LATERAL_DAMPERS)
        check_positive("fda_linear_amplitude", self.fda_linear_amplitude)
        check_positive("fda_linear_frequency", self.fda_linear_frequency)
        check(self.c_yd == 0 or (self.k_yd > 0 and self.m_yd > 0), "k_yd", self.k_yd,
              "> 0 with m_yd > 0 when c_yd > 0 (a yaw damper has a series stiffness)")

    @property
    def three_d(self) -> bool:
        return self.model == "3d"

    @property
    def has_yaw_fda(self) -> bool:
        """The car in 3-D with a yaw FDA per side."""
        return self.three_d and self.yaw_damper != "conventional"

    @property
    def has_lateral_fda(self) -> bool:
        """The car in 3-D with a lateral FDA per side."""
        return self.three_d and self.lateral_damper != "conventional"

    @property
    def has_conventional_yaw_damper(self) -> bool:
        return self.yaw_damper != "fda" and self.c_yd > 0

    @property
    def fda_linear_omega(self) -> float:
        """2 pi fda_linear_frequency [rad/s]."""
        return 2.0 * math.pi * self.fda_linear_frequency

    def fda_linear_damping(self, fda: FDAParams) -> float:
        """The equivalent damping of a yaw or lateral FDA's quadratic loss at the stated
        amplitude and frequency, 8/(3 pi) C_q omega X [N s/m] (the linear model's)."""
        return float(fda.equivalent_damping(self.fda_linear_omega, self.fda_linear_amplitude))


_LT = LateralParams()
#: the yaw FDA designs of docs/model/yaw_fda.md, from case 5's geometry and the
#: conventional yaw damper's series stiffness, moving mass and damping
YAW_FDA_PRESETS = yaw_presets(_LT.k_yd, _LT.m_yd, _LT.c_yd, _LT.fda_linear_omega,
                              _LT.fda_linear_amplitude)
#: the lateral FDA: case 5's geometry, alpha matched to the lateral damper's c_sy at the
#: same amplitude and frequency, its plunger spring the damper's rubber joints [A] 10 MN/m
LATERAL_FDA_PRESET = yaw_presets(10e6, _LT.m_yd, _LT.c_sy, _LT.fda_linear_omega,
                                 _LT.fda_linear_amplitude)["yaw-matched"]


PROFILES = ("conical", "s1002-60e1")
#: the standard wheel/rail pairs of the contact geometry (``ngt-fullcar contact``)
PROFILE_PAIRS = ("s1002-60e1",)
CREEP_LAWS = ("linear", "polach")


@dataclass(frozen=True)
class WheelRailParams(Params):
    """Wheel and rail profiles, creep law and materials of the car in 3-D.

    ``profile = "conical"``: conical wheels of the given equivalent conicity on knife-edge
    rails (docs/model/lateral.md); ``"s1002-60e1"``: new S1002 wheels on new 60E1 rails
    at ``rail_inclination``, ``gauge`` and ``flange_back`` (or CSV profiles,
    ``wheel_csv``/``rail_csv``), their contact tables over the lateral shift
    (docs/model/profiles.md). ``creep``: Kalker's linear theory or Polach's saturating
    law at ``friction``.
    """

    #: wheel/rail profile pair, one of PROFILES
    profile: str = "conical"
    #: equivalent conicity lambda of the conical profile [-]; [A] 0.2, the middle of the
    #: 0.05-0.4 range of new and worn wheels (S1002 on 60E1 1:40 has about 0.19 at 3 mm)
    conicity: float = 0.2
    #: creep law, one of CREEP_LAWS: Kalker's linear theory, or Polach's saturating law
    creep: str = "linear"
    #: coefficient of friction [-]; 0.4 dry rail (0.2 wet); used by saturating creep laws
    friction: float = 0.4
    #: include the spin creepage (f23, f33)
    spin: bool = False
    #: Young's modulus of wheel and rail [Pa]; steel 210 GPa
    E: float = 2.1e11
    #: Poisson's ratio [-]; 0.25, the value of Kalker's table with all four coefficients
    nu: float = 0.25
    #: transverse radius of the rail head at the contact [m]; 0.3 m, the crown of 60E1
    #: (EN 13674-1)
    rail_crown_radius: float = 0.3
    #: lateral wheelset displacement at which the flange meets the rail [m]; 6.2 mm, where
    #: new S1002 on new 60E1 1:40 (gauge 1435, flange back 1360 mm) goes into flange
    #: contact (``ngt-fullcar contact``; the Manchester benchmark's roll jumps between 6.0
    #: and 6.5 mm, tests/test_profiles.py). The conical profile has no flange: a run
    #: beyond this is outside its validity
    flange_clearance: float = 0.0062
    #: the rails' inclination towards the track centre [-]; 1:40, the European standard
    #: (1:20 on some networks)
    rail_inclination: float = 1.0 / 40.0
    #: track gauge [m], measured 14 mm below the top of the rails; 1.435 standard gauge
    gauge: float = 1.435
    #: the wheelset's flange-back (back-to-back) distance [m]; 1.360, the nominal value
    flange_back: float = 1.360
    #: the amplitude at which the linear model takes the equivalent conicity of a real
    #: profile [m] (EN 15302's harmonic linearization); 3 mm, EN 14363's reference
    linear_amplitude: float = 0.003
    #: a wheel profile of one's own (two-column CSV in mm, docs/model/profiles.md); ""
    #: the profile pair's standard wheel
    wheel_csv: str = ""
    #: a rail profile of one's own (two-column CSV in mm); "" the pair's standard rail
    rail_csv: str = ""

    def validate(self) -> None:
        check_choice("profile", self.profile, PROFILES)
        check(0 < self.conicity <= 0.6, "conicity", self.conicity, "in (0, 0.6]")
        check_choice("creep", self.creep, CREEP_LAWS)
        check(0 < self.friction <= 1, "friction", self.friction, "in (0, 1]")
        check(1e10 <= self.E <= 1e12, "E", self.E, "in [1e10, 1e12] Pa")
        check(0 <= self.nu <= 0.5, "nu", self.nu, "in [0, 0.5]")
        check(0.01 <= self.rail_crown_radius <= 10, "rail_crown_radius", self.rail_crown_radius,
              "in [0.01, 10] m")
        check(0.001 <= self.flange_clearance <= 0.02, "flange_clearance", self.flange_clearance,
              "in [0.001, 0.02] m")
        check(0.0 <= self.rail_inclination <= 0.1, "rail_inclination", self.rail_inclination,
              "in [0, 0.1] (1:40 is 0.025, 1:20 is 0.05)")
        check(1.0 <= self.gauge <= 1.7, "gauge", self.gauge, "in [1.0, 1.7] m")
        check(0.0005 <= self.linear_amplitude <= 0.008, "linear_amplitude",
              self.linear_amplitude, "in [0.0005, 0.008] m")
        check(0.9 <= self.flange_back <= self.gauge - 0.02, "flange_back", self.flange_back,
              "in [0.9 m, gauge - 0.02 m]")


#: the Manchester benchmark vehicle 1 [MB] (the standard case for comparing codes); what
#: no public source gives is a stated assumption, named here
MB1_VEHICLE = VehicleParams(
    name="Manchester benchmark vehicle 1",
    m_carbody=32000.0,                  # [MB] all three sources
    i_carbody_roll=56800.0,             # [MB] OpenVSD
    i_carbody_pitch=1.97e6,             # [MB] OpenVSD, TTB-2D
    carbody_length=25.0,                # [MB] TTB-2D: 19 m between pivots + 3 m overhang each end
    bogie_semi_distance=9.5,            # [MB] all three sources
    m_bogie=2615.0,                     # [MB]
    i_bogie_roll=1722.0,                # [MB] OpenVSD
    i_bogie_pitch=1476.0,               # [MB]
    wheelbase_semi=1.28,                # [MB] TTB-2D and riccardoferrara (OpenVSD: 1.25)
    m_wheelset=1813.0,                  # [MB]
    i_wheelset_roll=1120.0,             # [MB] OpenVSD
    wheel_radius=0.46,                  # [MB]
    contact_semi_width=0.75,            # [MB] OpenVSD: contact points 1.5 m apart
    primary_semi_width=1.0,             # [MB] OpenVSD
    secondary_semi_width=1.0,           # [MB] OpenVSD
    k_primary=1.22e6,                   # [MB] OpenVSD and Sresakoolchai (TTB-2D 1.2e6)
    c_primary=4000.0,                   # [MB] all sources
    k_secondary=0.43e6,                 # [MB] OpenVSD, TTB-2D
    c_secondary=20000.0,                # [MB]
    floor_height=0.0)
MB1_LATERAL = LateralParams(
    z_carbody=1.8,                      # [MB] OpenVSD
    z_bogie=0.6,                        # [MB] OpenVSD
    z_secondary_bottom=0.525,           # [MB] OpenVSD
    z_secondary_top=1.15,               # [MB] OpenVSD
    z_secondary_lateral=0.8375,         # [A] half way between the seats
    z_primary_top=1.0,                  # [MB] OpenVSD (doubtful: above the frame's centre)
    z_floor=1.2,                        # [A] a single-deck coach floor
    i_carbody_yaw=1.97e6,               # [MB] OpenVSD
    i_bogie_yaw=3067.0,                 # [MB] OpenVSD
    i_wheelset_yaw=1120.0,              # [MB] OpenVSD
    k_px=31.391e6, k_py=3.884e6,        # [MB] OpenVSD
    c_px=0.0, c_py=0.0,                 # [A] none (OpenVSD's 15 and 2 kN s/m have no other source)
    k_sx=0.16e6, k_sy=0.16e6,           # [MB] OpenVSD
    c_sx=0.0,                           # the longitudinal damping is the yaw damper below
    c_sy=32e3,                          # [MB] OpenVSD secondary lateral damping
    k_arb=0.0,                          # [A] none (not in the sources read)
    # [MB] OpenVSD: a linear longitudinal damper of 25 kN s/m per side at the secondary
    # springs (1.0 m); [A] in series with a stiff joint, as our yaw dampers
    c_yd=25e3, k_yd=20e6, m_yd=10.0, n_yd=1, yaw_damper_semi_width=1.0,
    z_yaw_damper=0.8375,
    bump_stop_gap=0.04, k_bump_stop=0.0)  # [A] none
#: vehicle presets (``--vehicle``): the vertical and the 3-D data
VEHICLES = {"ngt": (VehicleParams(), LateralParams()), "mb1": (MB1_VEHICLE, MB1_LATERAL)}


# --------------------------------------------------------------------------
# car body: rigid or flexible
# --------------------------------------------------------------------------

CARBODY_MODELS = ("rigid", "flexible")
#: the car-body rigid modes (bounce, pitch, roll on the secondary suspension) lie at
#: 0.6-1.5 Hz; an elastic mode must lie clearly above them [Hz]
MIN_BENDING_HZ = 2.0


@dataclass(frozen=True)
class CarbodyParams(Params):
    """The car body: a rigid body, or flexible (a uniform free-free beam, modally reduced).

    The flexible car body is a uniform Euler-Bernoulli beam over ``carbody_length`` with
    the rigid body's mass, pitch and roll inertia (``ngt_fullcar.carbody``). Its
    bending stiffness EI follows from the first vertical bending frequency,
    f1 = (4.730^2 / (2 pi L^2)) sqrt(EI / mu), mu = m / L; the torsion stiffness GJ
    from the first torsion frequency, f_t = (1 / (2 L)) sqrt(GJ / (I_roll / L)).
    """

    #: "rigid" (one rigid body) or "flexible" (rigid-body motion plus elastic modes)
    model: str = "rigid"
    #: first free-free vertical bending frequency [Hz]; [A] 10 Hz: long, light
    #: high-speed car bodies have it at 7-12 Hz, and designs aim at >= 10 Hz to stay
    #: above the range of highest human sensitivity (4-8 Hz)
    bending_hz: float = 10.0
    #: modal damping ratio of every elastic mode [-]; [A] 2 %, the usual value
    #: for welded/extruded car-body shells with interior
    damping_ratio: float = 0.02
    #: include the second vertical bending mode (f2 = (7.853 / 4.730)^2 f1 = 2.76 f1)
    second_bending: bool = False
    #: include the first torsion mode (excited by crosslevel)
    torsion: bool = False
    #: first free-free torsion frequency [Hz]; [A] 12 Hz: the first torsion mode of
    #: passenger car bodies lies in the 10-15 Hz range, usually just above the first
    #: vertical bending (a stated assumption; no value for the NGT car is published)
    torsion_hz: float = 12.0
    #: floor points evaluated along the car, evenly from x = -L/2 to +L/2
    n_floor_points: int = 11
    #: longest element of the finite-element beam [m]; 0.325 m (80 elements over 26 m,
    #: a station every L/80): the lumped-mass discretization error of the bending
    #: frequencies is -0.04 % (first) and -0.07 % (second), of the torsion +0.005 %
    element_length: float = 0.325

    def validate(self) -> None:
        check_choice("model", self.model, CARBODY_MODELS)
        check_positive("bending_hz", self.bending_hz)
        check(self.bending_hz >= MIN_BENDING_HZ, "bending_hz", self.bending_hz,
              f">= {MIN_BENDING_HZ:g} Hz (above the car-body rigid modes, 0.6-1.5 Hz)")
        check(0 <= self.damping_ratio < 1, "damping_ratio", self.damping_ratio, "in [0, 1)")
        check_positive("torsion_hz", self.torsion_hz)
        check(self.torsion_hz >= MIN_BENDING_HZ, "torsion_hz", self.torsion_hz,
              f">= {MIN_BENDING_HZ:g} Hz (above the car-body rigid modes, 0.6-1.5 Hz)")
        check(isinstance(self.n_floor_points, int) and 2 <= self.n_floor_points <= 201,
              "n_floor_points", self.n_floor_points,
              "an integer in [2, 201] ([A] 201: a point every 13 cm of the car body)")
        check_positive("element_length", self.element_length)
        check(0.05 <= self.element_length <= 2.0, "element_length", self.element_length,
              "in [0.05, 2] m (the second bending mode needs at least 13 elements over 26 m; "
              "[A] 0.05 m: 520 elements, converged far below that)")

    @property
    def flexible(self) -> bool:
        return self.model == "flexible"


# --------------------------------------------------------------------------
# track model B and wheel-rail contact
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class TrackModelParams(Params):
    """Moving track model B under each wheelset [T4.4], as the study's Dymola model used it.

    The rails are rigidly joined to the sleeper (the study's "sleeper and rail" mass
    690 + 2 x 20 kg; the rail-pad stiffness of Chaar and Berg is not given in the
    study). The sleeper bounces and rolls, on one sleeper support under each rail;
    each support stands on its own ballast mass, on a ballast support to ground.
    """

    #: rail mass per rail [kg]; m1 [T4.4]
    m_rail: float = _TB["m_rail"]
    #: sleeper mass [kg]; m2 [T4.4]
    m_sleeper: float = _TB["m_sleeper"]
    #: sleeper roll inertia [kg m^2]; J [T4.4] (the rails add 2 m1 (0.75 m)^2 on top)
    i_sleeper_roll: float = _TB["i_sleeper_roll"]
    #: ballast mass under each rail [kg]; m3 [T4.4]
    m_ballast: float = _TB["m_ballast"]
    #: sleeper support stiffness under each rail [N/m]; kz23 = 115 MN/m [T4.4]
    k_sleeper_support: float = _TB["k_sleeper_support"]
    #: sleeper support damping under each rail [N s/m]; cz23 = 1700 kN s/m [T4.4]
    c_sleeper_support: float = _TB["c_sleeper_support"]
    #: ballast support stiffness under each rail [N/m]; kz3 = 5600 MN/m [T4.4]
    k_ballast_support: float = _TB["k_ballast_support"]
    #: ballast support damping under each rail [N s/m]; cz3 = 2000 kN s/m [T4.4]
    c_ballast_support: float = _TB["c_ballast_support"]
    #: lateral semi-distance of the supports [m]; [A] under the rails, 0.75 m
    support_semi_width: float = 0.75

    def validate(self) -> None:
        for f in fields(self):
            check_positive(f.name, getattr(self, f.name))


@dataclass(frozen=True)
class ContactParams(Params):
    """Wheel-rail contact: one linearized Hertzian spring per wheel.

    The default stiffness is [GD]'s tangent at the NGT static wheel load
    (62.4 t x 9.81 / 8 = 76.5 kN) for R = 0.46 m: 1.51e9 N/m. It is a
    parameter, not recomputed, so that a user can set it directly.
    """

    #: contact stiffness per wheel [N/m]; see the class docstring
    k_contact: float = 1.51e9
    #: contact damping per wheel [N s/m]; [A] none (Hertz contact is nearly lossless;
    #: the track supports carry the damping)
    c_contact: float = 0.0

    def validate(self) -> None:
        check_positive("k_contact", self.k_contact)
        check_nonnegative("c_contact", self.c_contact)


# --------------------------------------------------------------------------
# irregularities and track layout
# --------------------------------------------------------------------------

PSD_NAMES = ("horizontal-low", "horizontal-high", "vertical-low", "vertical-high",
             "crosslevel-low", "crosslevel-high")
LAYOUT_NAMES = ("test-track-3", "straight", "curve-r600")


@dataclass(frozen=True)
class TrackParams(Params):
    """Track excitation: design geometry (layout) and random irregularities.

    The irregularities are ERRI B176 spectra (docs/study.md section 5),
    synthesized with random phases between ``lambda_min`` and ``lambda_max``.
    The band is the decisive choice for comfort: 3 m is the short end of the
    measured range of ERRI B176; 150 m reaches 0.8 Hz at 440 km/h, below the
    car-body bounce and pitch modes, so those modes are excited. EN 14363 asks for
    wavelengths up to 70 m (D1) or 150 m (D2) at high speed.
    """

    #: vertical irregularity spectrum (level), one of PSD_NAMES
    psd_vertical: str = "vertical-high"
    #: crosslevel irregularity spectrum, one of PSD_NAMES
    psd_crosslevel: str = "crosslevel-high"
    #: alignment (lateral) irregularity spectrum, one of PSD_NAMES (the car in 3-D)
    psd_lateral: str = "horizontal-high"
    #: shortest wavelength synthesized [m]
    lambda_min: float = 3.0
    #: longest wavelength synthesized [m]
    lambda_max: float = 150.0
    #: spacing of the synthesized profile [m]; 0.1 m resolves 3 m waves with 30 points
    dx: float = 0.1
    #: design layout, one of LAYOUT_NAMES
    layout: str = "test-track-3"
    #: include the design geometry (gradients, cant)
    geometry: bool = True
    #: include the random irregularities
    irregularities: bool = True
    #: include the alignment irregularity (the car in 3-D; the vertical model has none)
    alignment: bool = True
    #: where along the layout the car's centre starts [m]; [A] 100 m lead-in,
    #: so the trailing wheels start on track that exists
    start_x: float = 100.0
    #: a mixed track (docs/model/scheduled_fda.md): the wavelengths above ``mixed_split``
    #: fade in from this track position [m] over one lambda_max (raised cosine), those
    #: below it run everywhere; 0: off, the whole band everywhere
    long_waves_from: float = 0.0
    #: the mixed track's split wavelength [m]; [A] 25 m, the short band of the robust set
    mixed_split: float = 25.0

    def validate(self) -> None:
        check_choice("psd_vertical", self.psd_vertical, PSD_NAMES)
        check_choice("psd_crosslevel", self.psd_crosslevel, PSD_NAMES)
        check_choice("psd_lateral", self.psd_lateral, PSD_NAMES)
        check_positive("lambda_min", self.lambda_min)
        check_positive("lambda_max", self.lambda_max)
        check(self.lambda_min < self.lambda_max, "lambda_min", self.lambda_min,
               f"< lambda_max = {self.lambda_max}")
        check_positive("dx", self.dx)
        check(self.dx >= 1e-3, "dx", self.dx,
              ">= 1e-3 m ([A] 1 mm: 3000 points per shortest wave of 3 m)")
        check(self.dx <= self.lambda_min / 4, "dx", self.dx,
               f"<= lambda_min/4 = {self.lambda_min / 4} (at least 4 points per shortest wave)")
        check_choice("layout", self.layout, LAYOUT_NAMES)
        check_nonnegative("start_x", self.start_x)
        check(self.start_x <= 1e5, "start_x", self.start_x,
              "<= 1e5 m ([A] 100 km: beyond every layout, Test Track 3 is shorter)")
        check_nonnegative("long_waves_from", self.long_waves_from)
        check(self.long_waves_from <= 1e5, "long_waves_from", self.long_waves_from,
              "<= 1e5 m (as start_x)")
        if self.long_waves_from > 0:
            check(self.lambda_min < self.mixed_split < self.lambda_max, "mixed_split",
                  self.mixed_split, f"in (lambda_min, lambda_max) = ({self.lambda_min:g}, "
                  f"{self.lambda_max:g}) m")


# --------------------------------------------------------------------------
# run settings
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class SolverParams(Params):
    """Exudyn solver settings (generalized-alpha at a fixed step, modified Newton).

    The step and the Newton tolerance are justified by the step-halving and
    tolerance tests (``tests/test_model_fullcar.py``) and the measurements of
    ``docs/performance.md``."""

    #: time step [s]; 1.25 ms: halving it changes the rms floor acceleration and Wz by
    #: < 5e-4 and the dynamic wheel-force rms by 0.33 % (< 0.5 %, the step-halving
    #: criterion), and saves 20 % of the steps against 1 ms
    step: float = 1.25e-3
    #: spectral radius at infinity of generalized-alpha; [A] 0.8 damps the stiff
    #: contact/track modes (200-1500 Hz) and leaves the band below 80 Hz intact
    spectral_radius: float = 0.8
    #: Newton relative tolerance; 1e-2: one Newton iteration per step (the Jacobian is
    #: refreshed every 0.1 s), and the rms values change by < 3e-4 (FDA stroke < 8e-4)
    #: against 1e-8
    newton_rel_tol: float = 1e-2
    #: reuse the Jacobian (modified Newton); the car is nearly linear
    modified_newton: bool = True

    def validate(self) -> None:
        check_positive("step", self.step)
        check(self.step <= 0.01, "step", self.step, "<= 0.01 s (the comfort band needs it)")
        check(0 <= self.spectral_radius <= 1, "spectral_radius", self.spectral_radius,
               "in [0, 1]")
        check_positive("newton_rel_tol", self.newton_rel_tol)


#: the highest running speed the model accepts [km/h]: above the rail speed record
MAX_SPEED_KMH = 600.0


@dataclass(frozen=True)
class RunSettings(Params):
    """What one run simulates: speed, duration, seed and the evaluation window."""

    #: running speed [m/s]; 440 km/h, the speed of the study's Table 5.2 runs (section 5.4)
    speed: float = 440.0 / 3.6
    #: simulated time [s]; 100 s as in the study
    duration: float = 100.0
    #: irregularity seed; the same seed gives the same track for every case
    seed: int = 1
    #: share of the run evaluated for comfort; the study's "percentage of running
    #: distance 90": the first 10 % (settling) is dropped
    eval_fraction: float = 0.9
    #: sensor output rate [Hz]; every second step at 1 ms (>= 200 Hz needed by the comfort
    #: filters; 500 Hz changes the rms results by < 2e-5 relative, halves the sensor
    #: storage time and memory)
    output_rate: float = 500.0

    def validate(self) -> None:
        check_positive("speed", self.speed)
        # the model's validity: wheel-rail contact as a linear spring, no aerodynamics;
        # beyond the rail speed record (574.8 km/h, 2007) nothing is known about the car
        check(self.speed <= MAX_SPEED_KMH / 3.6, "speed", self.speed,
              f"<= {MAX_SPEED_KMH:g} km/h = {MAX_SPEED_KMH / 3.6:.4g} m/s (the validity of the model)")
        check_positive("duration", self.duration)
        check(0 <= self.seed < 2 ** 32, "seed", self.seed,
              "an integer in [0, 2^32) (numpy seeds draw 32-bit words)")
        check(0 < self.eval_fraction <= 1, "eval_fraction", self.eval_fraction, "in (0, 1]")
        check(self.output_rate >= 200, "output_rate", self.output_rate, ">= 200 Hz")


#: the lowest sensor rate the comfort filters accept [Hz] (Nyquist at the top of the
#: 0.4-80 Hz comfort band); kept equal to ``ngt_fullcar.comfort.FS_MIN``
MIN_OUTPUT_RATE = 160.0
#: the shortest evaluation window [s]: one EN 12299 block of 5 s
MIN_EVALUATION_S = 5.0


def output_period(output_rate: float, step: float) -> float:
    """The sensor period [s]: the whole number of steps closest to 1/output_rate, at least one."""
    return max(1, int(round(1.0 / (output_rate * step)))) * step


@dataclass(frozen=True)
class ModelParams(Params):
    """Everything that defines one full-car run (the unit of TOML files).

    ``fda`` is the FDA at each of the four secondary points (None: the conventional
    car). The tables of a TOML file are the field names: ``[vehicle]``,
    ``[track_model]``, ``[contact]``, ``[track]``, ``[solver]``, ``[run]``, ``[fda]``,
    ``[carbody]``, ``[lateral]`` and ``[wheelrail]`` (the car in 3-D).
    """

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    track_model: TrackModelParams = field(default_factory=TrackModelParams)
    contact: ContactParams = field(default_factory=ContactParams)
    track: TrackParams = field(default_factory=TrackParams)
    solver: SolverParams = field(default_factory=SolverParams)
    run: RunSettings = field(default_factory=RunSettings)
    fda: FDAParams | None = None
    carbody: CarbodyParams = field(default_factory=CarbodyParams)
    lateral: LateralParams = field(default_factory=LateralParams)
    wheelrail: WheelRailParams = field(default_factory=WheelRailParams)
    #: the yaw FDA per side (lateral.yaw_damper "fda" or "fda+conventional")
    yaw_fda: FDAParams = field(default_factory=lambda: YAW_FDA_PRESETS["yaw-matched"])
    #: the lateral FDA per side (lateral.lateral_damper "fda" or "fda+conventional")
    lateral_fda: FDAParams = field(default_factory=lambda: LATERAL_FDA_PRESET)

    @property
    def has_fda(self) -> bool:
        """Any FDA in the car: at the secondary points, in the yaw or the lateral path."""
        return (self.fda is not None or self.lateral.has_yaw_fda
                or self.lateral.has_lateral_fda)

    def validate(self) -> None:
        # checks across sections, before any computing (each names the parameter to change)
        h, run = self.solver.step, self.run
        n_steps = int(round(run.duration / h))
        check(n_steps >= 10, "run.duration", run.duration,
              f">= 10 steps of solver.step = {h:g} s")
        fs = 1.0 / output_period(run.output_rate, h)
        check(fs >= MIN_OUTPUT_RATE, "solver.step", h,
              f"<= {1 / MIN_OUTPUT_RATE:g} s: the sensors sample once per step at most, and the "
              f"comfort filters need >= {MIN_OUTPUT_RATE:g} Hz (run.output_rate = "
              f"{run.output_rate:g} Hz gives {fs:g} Hz)")
        window = run.eval_fraction * run.duration
        check(window >= MIN_EVALUATION_S, "run.duration", run.duration,
              f">= {MIN_EVALUATION_S / run.eval_fraction:g} s: the evaluated last "
              f"{100 * run.eval_fraction:g} % must hold at least one {MIN_EVALUATION_S:g} s "
              "comfort block")
        if self.fda is not None and self.fda.variant == "active" and self.fda.controller == "external":
            raise ParameterError("fda.controller = 'external' is not allowed in a run: it takes "
                                 "alpha from outside through the FMU input alpha_cmd_in (Simpack, "
                                 "Dymola); runs use passive, skyhook or adaptive")
        for nm, on in (("yaw_damper", self.lateral.yaw_damper), ("lateral_damper",
                                                                  self.lateral.lateral_damper)):
            if on != "conventional" and not self.lateral.three_d:
                raise ParameterError(f"lateral.{nm} = {on!r} is not allowed with lateral.model "
                                     "= 'vertical': the yaw and lateral FDAs need --model 3d")
        if (self.fda is not None and self.fda.variant == "active"
                and (self.lateral.has_yaw_fda or self.lateral.has_lateral_fda)):
            raise ParameterError("fda.variant = 'active' is not allowed with a yaw or lateral "
                                 "FDA: the controlled cross-section runs with lateral.yaw_damper "
                                 "and lateral.lateral_damper 'conventional'")
        for nm in ("yaw_fda", "lateral_fda"):
            f = getattr(self, nm)
            check(f.variant != "active", f"{nm}.variant", f.variant,
                  "'passive' or 'orifice' (a controlled cross-section is for the secondary FDA)")
        if self.lateral.three_d and self.carbody.flexible:
            raise ParameterError("carbody.model = 'flexible' is not allowed with lateral.model = "
                                 "'3d': the car in 3-D has a rigid car body")
        if self.lateral.three_d:
            v, lt = self.vehicle, self.lateral
            check(lt.z_floor < lt.z_carbody + 2.0, "lateral.z_floor", lt.z_floor,
                  f"< lateral.z_carbody + 2 m = {lt.z_carbody + 2:g} m")
            check(v.wheel_radius < lt.z_bogie, "lateral.z_bogie", lt.z_bogie,
                  f"> vehicle.wheel_radius = {v.wheel_radius:g} m")
        dx_run = run.speed * h
        check(dx_run <= self.track.lambda_min / 4, "solver.step", h,
              f"<= {self.track.lambda_min / 4 / run.speed:.4g} s: at {run.speed * KMH:g} km/h a "
              f"step covers {dx_run:.3f} m, and the shortest wave ({self.track.lambda_min:g} m) "
              "needs at least 4 steps")


#: the tables a parameter file may have (the fields of ``ModelParams``)
TOML_TABLES = tuple(f.name for f in fields(ModelParams))


def load_toml(path: str | Path, base: ModelParams | None = None,
              data: dict | None = None) -> ModelParams:
    """Read a TOML file of overrides onto ``base`` (default: the embedded defaults).

    An ``[fda]`` table applies to ``base.fda`` (it needs an FDA in ``base``).

    Parameters
    ----------
    path : str or Path
        The TOML file (not read when ``data`` is given).
    base : ModelParams, optional
        The parameters the file overrides; default ``ModelParams()``.
    data : dict, optional
        Tables already read with ``ngt_fullcar.paramtools.read_toml``.
    """
    data = dict(read_toml(path) if data is None else data)
    base = base or ModelParams()
    if "fda" in data and base.fda is None:
        raise ParameterError("the [fda] table needs a case with an FDA (case 1..5), "
                             "not the baseline")
    return ModelParams.from_dict(data, base)
