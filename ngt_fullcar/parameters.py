"""Parameters of the vehicle, the track model, the excitation and the run.

Every value the package uses lives here, as a frozen dataclass in SI units, with
its source or the assumption behind it in the field's docstring (the ``#:``
comment above it). Users override values from TOML files; unknown keys are
rejected with a suggestion.

Sources
-------
[REF]   ../shared/REFERENCE.md, the clean extract of the study (KTH/DLR 2016).
[T4.10] the study's Table 4.10, one quarter of the NGT leading car.
[T4.4]  the study's Table 4.4, track model B (Chaar and Berg, 2006).
[GD]    Garg and Dukkipati, Dynamics of Railway Vehicle Systems, 1984:
        Hertz constant G = 3.86e-8 R^-0.115 m/N^(2/3).
[IW]    Iwnicki, The Manchester Benchmarks for Rail Vehicle Simulation,
        Vehicle System Dynamics 30 (1998); Table 4.3 of the study.
[A]     stated assumption (no published value); see the rationale given.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
import typing
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path
from typing import Any

G_ACC = 9.81
"""Gravitational acceleration [m/s^2], the value EN 14363 and the study use."""


class ParameterError(ValueError):
    """A parameter is outside its allowed range, or a key is unknown."""


# --------------------------------------------------------------------------
# validation and (de)serialization shared by every parameter set
# --------------------------------------------------------------------------

def _check(cond: bool, name: str, value: Any, allowed: str) -> None:
    if not cond:
        raise ParameterError(f"{name} = {value!r} is not allowed: must be {allowed}")


def check_positive(name: str, value: float) -> None:
    """Raise ParameterError unless ``value`` is a finite number > 0."""
    _check(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
           name, value, "a finite number > 0")


def check_nonnegative(name: str, value: float) -> None:
    """Raise ParameterError unless ``value`` is a finite number >= 0."""
    _check(isinstance(value, (int, float)) and math.isfinite(value) and value >= 0,
           name, value, "a finite number >= 0")


def check_choice(name: str, value: str, choices: typing.Iterable[str]) -> None:
    """Raise ParameterError unless ``value`` is one of ``choices`` (with a suggestion)."""
    choices = list(choices)
    if value not in choices:
        hint = difflib.get_close_matches(str(value), choices, n=1)
        extra = f" (did you mean {hint[0]!r}?)" if hint else ""
        raise ParameterError(f"{name} = {value!r} is not allowed: must be one of "
                             f"{', '.join(choices)}{extra}")


class _Params:
    """Mixin: range checks in ``validate``, dict/TOML round trips, ``replace``."""

    _prefix = ""

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:  # overridden
        pass

    def replace(self, **changes: Any):
        """Return a copy with ``changes`` applied (and validated)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """Nested plain dict of the values."""
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.to_dict() if is_dataclass(v) else (list(v) if isinstance(v, tuple) else v)
        return out

    @classmethod
    def from_dict(cls, data: dict, base=None, where: str = ""):
        """Build from a (partial) dict; missing keys keep ``base`` (or default) values.

        Raises
        ------
        ParameterError
            For an unknown key, with the closest known key as suggestion.
        """
        base = base if base is not None else cls()
        names = {f.name: f for f in fields(cls)}
        changes = {}
        hints = typing.get_type_hints(cls)
        for key, value in data.items():
            if key not in names:
                hint = difflib.get_close_matches(key, list(names), n=1)
                extra = f"; did you mean {where}{hint[0]!r}?" if hint else ""
                raise ParameterError(f"unknown parameter {where}{key!r}{extra} "
                                     f"(known: {', '.join(names)})")
            current = getattr(base, key)
            if is_dataclass(current):
                if not isinstance(value, dict):
                    raise ParameterError(f"{where}{key} must be a table of parameters")
                changes[key] = type(current).from_dict(value, current, f"{where}{key}.")
            else:
                if hints.get(key) in (float, "float") and isinstance(value, int) \
                        and not isinstance(value, bool):
                    value = float(value)
                if isinstance(current, tuple) and isinstance(value, list):
                    value = tuple(value)
                changes[key] = value
        try:
            return dataclasses.replace(base, **changes)
        except ParameterError as exc:
            raise ParameterError(f"{where}{exc}") from None


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if v is None:
        raise ParameterError("TOML cannot store None")
    raise TypeError(type(v))


def dumps_toml(data: dict, prefix: str = "") -> str:
    """Write a nested dict of scalars and tables as TOML text (enough for our parameters)."""
    lines, tables = [], []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif v is not None:
            lines.append(f"{k} = {_toml_value(v)}")
    out = "\n".join(lines) + ("\n" if lines else "")
    for k, v in tables:
        name = f"{prefix}{k}"
        out += f"\n[{name}]\n" + dumps_toml(v, name + ".")
    return out


# --------------------------------------------------------------------------
# vehicle
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class VehicleParams(_Params):
    """The NGT leading car: car body on two bogies, each with two wheelsets.

    Masses and suspension come from [T4.10] (one quarter of the car), multiplied
    out as the issue describes. Geometry and inertias are not published; each is
    a stated assumption [A] with its rationale. Units are SI.
    """

    name: str = "NGT leading car"
    #: car-body mass [kg]; 4 x 12000 kg from [T4.10]
    m_carbody: float = 48000.0
    #: car-body roll inertia about its centre of mass [kg m^2]; [A] uniform box
    #: 2.9 m wide, 4.3 m high (double-deck): m (w^2 + h^2) / 12
    i_carbody_roll: float = 48000.0 * (2.9**2 + 4.3**2) / 12.0
    #: car-body pitch inertia [kg m^2]; [A] uniform beam of length 26.0 m: m L^2 / 12
    i_carbody_pitch: float = 48000.0 * 26.0**2 / 12.0
    #: car-body length [m]; [A] 26 m, typical of double-deck high-speed end cars
    #: (TGV Duplex power-car adjacent trailers 21.8 m, ICE 3 end car 25.7 m)
    carbody_length: float = 26.0
    #: bogie pivot semi-distance a [m] (front pivot at +a); [A] 2a = 19 m, as in
    #: the Manchester benchmark vehicle [IW] and close to ICE 3 (17.4 m)
    bogie_semi_distance: float = 9.5
    #: bogie-frame mass [kg]; 2 x 2694 kg from [T4.10]
    m_bogie: float = 2 * 2694.0
    #: bogie-frame roll inertia [kg m^2]; [A] frame of 5388 kg, about 2.2 m x 0.6 m
    #: cross-section: m (2.2^2 + 0.6^2) / 12
    i_bogie_roll: float = 2 * 2694.0 * (2.2**2 + 0.6**2) / 12.0
    #: bogie-frame pitch inertia [kg m^2]; [A] frame of about 3.4 m x 0.6 m:
    #: m (3.4^2 + 0.6^2) / 12
    i_bogie_pitch: float = 2 * 2694.0 * (3.4**2 + 0.6**2) / 12.0
    #: bogie wheelbase semi-distance [m] (wheelsets at +-this from the pivot);
    #: [A] 2.5 m wheelbase, the usual value of high-speed bogies (ICE 3 SF 500)
    wheelbase_semi: float = 1.25
    #: wheelset mass [kg]; 916 kg per wheel pair from [T4.10]
    m_wheelset: float = 916.0
    #: wheelset roll inertia [kg m^2]; [A] about 0.5 m_ws (1.0 m)^2, typical of
    #: 1435 mm gauge wheelsets (Manchester benchmark: 1120 for 1813 kg)
    i_wheelset_roll: float = 916.0 * 0.5
    #: nominal wheel rolling radius [m]; [A] 0.46 m (920 mm new wheels)
    wheel_radius: float = 0.46
    #: wheel-rail contact point lateral semi-distance [m]; REFERENCE.md: +-0.75 m
    contact_semi_width: float = 0.75
    #: primary spring lateral semi-distance [m]; [A] 1.0 m (axle boxes outside the wheels)
    primary_semi_width: float = 1.0
    #: secondary spring lateral semi-distance [m]; [A] 1.0 m (air springs under the sole bar)
    secondary_semi_width: float = 1.0
    #: primary vertical stiffness per wheel [N/m]; 4e6 N/m per quarter [T4.10],
    #: shared by the two wheels of that quarter
    k_primary: float = 4.0e6 / 2
    #: primary vertical damping per wheel [N s/m]; 1.24e5 per quarter [T4.10], halved
    c_primary: float = 1.24e5 / 2
    #: secondary vertical stiffness at each of the four points [N/m]; [T4.10]
    k_secondary: float = 3.54e5
    #: secondary vertical damping at each of the four points [N s/m]; [T4.10]
    c_secondary: float = 13035.0
    #: car-body centre of mass height above the secondary springs [m]; [A]. Enters
    #: only the floor-point geometry, since lateral motion is held.
    floor_height: float = 0.0

    def validate(self) -> None:
        for f in fields(self):
            if f.name == "name":
                continue
            v = getattr(self, f.name)
            if f.name == "floor_height":
                _check(isinstance(v, (int, float)) and math.isfinite(v), f.name, v, "finite")
            else:
                check_positive(f.name, v)
        _check(self.bogie_semi_distance < self.carbody_length / 2, "bogie_semi_distance",
               self.bogie_semi_distance, f"< carbody_length/2 = {self.carbody_length / 2}")
        _check(self.wheelbase_semi < self.bogie_semi_distance, "wheelbase_semi",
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

    @property
    def static_wheel_load(self) -> float:
        """Static vertical force of one wheel on the rail [N] (symmetric car)."""
        return self.total_mass * G_ACC / 8


def manchester_benchmark_1() -> VehicleParams:
    """The Manchester benchmark vehicle 1 [IW], in its vertical data.

    Masses and suspension as in the study's Table 4.3 (one quarter: wheelset 1813 kg,
    half bogie 1307.5 kg, quarter car body 8000 kg, k_p 2.4e6 per wheelset, k_s 4.3e5,
    c_s 20000). Inertias and geometry as published by Iwnicki (1998): car body
    Ixx 56800, Iyy 1970000; bogie Ixx 1722, Iyy 1476; wheelset Ixx 1120 kg m^2;
    bogie centres 19 m apart, wheelbase 2.56 m, primary and secondary springs
    at +-1.0 m. The primary damper (8000 N s/m per wheelset, Table 4.3) is split
    between the two wheels.
    """
    return VehicleParams(
        name="Manchester benchmark vehicle 1",
        m_carbody=32000.0, i_carbody_roll=56800.0, i_carbody_pitch=1.97e6,
        carbody_length=24.0, bogie_semi_distance=9.5,
        m_bogie=2615.0, i_bogie_roll=1722.0, i_bogie_pitch=1476.0,
        wheelbase_semi=1.28, m_wheelset=1813.0, i_wheelset_roll=1120.0,
        wheel_radius=0.46, contact_semi_width=0.75,
        primary_semi_width=1.0, secondary_semi_width=1.0,
        k_primary=2.4e6 / 2, c_primary=8000.0 / 2,
        k_secondary=4.3e5, c_secondary=20000.0,
    )


# --------------------------------------------------------------------------
# track model B and wheel-rail contact
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class TrackModelParams(_Params):
    """Moving track model B under each wheelset [T4.4], as the study's Dymola model used it.

    The rails are rigidly joined to the sleeper (the study's "sleeper and rail" mass
    690 + 2 x 20 kg; the rail-pad stiffness of Chaar and Berg is not given in the
    study). The sleeper bounces and rolls, on one sleeper support under each rail;
    each support stands on its own ballast mass, on a ballast support to ground.
    """

    #: rail mass per rail [kg]; m1 [T4.4]
    m_rail: float = 20.0
    #: sleeper mass [kg]; m2 [T4.4]
    m_sleeper: float = 690.0
    #: sleeper roll inertia [kg m^2]; J [T4.4] (the rails add 2 m1 (0.75 m)^2 on top)
    i_sleeper_roll: float = 300.0
    #: ballast mass under each rail [kg]; m3 [T4.4]
    m_ballast: float = 15000.0
    #: sleeper support stiffness under each rail [N/m]; kz23 = 115 MN/m [T4.4]
    k_sleeper_support: float = 115e6
    #: sleeper support damping under each rail [N s/m]; cz23 = 1700 kN s/m [T4.4]
    c_sleeper_support: float = 1.7e6
    #: ballast support stiffness under each rail [N/m]; kz3 = 5600 MN/m [T4.4]
    k_ballast_support: float = 5.6e9
    #: ballast support damping under each rail [N s/m]; cz3 = 2000 kN s/m [T4.4]
    c_ballast_support: float = 2.0e6
    #: lateral semi-distance of the supports [m]; [A] under the rails, 0.75 m
    support_semi_width: float = 0.75

    def validate(self) -> None:
        for f in fields(self):
            check_positive(f.name, getattr(self, f.name))


def linearized_hertz_stiffness(wheel_load: float, wheel_radius: float) -> float:
    """Linearized Hertzian contact stiffness dQ/d(delta) [N/m] [GD].

    With delta = G Q^(2/3) and G = 3.86e-8 R^-0.115 (m/N^(2/3)), the tangent
    stiffness at the static load Q is 3/2 Q^(1/3) / G.
    """
    check_positive("wheel_load", wheel_load)
    check_positive("wheel_radius", wheel_radius)
    g = 3.86e-8 * wheel_radius ** -0.115
    return 1.5 * wheel_load ** (1.0 / 3.0) / g


@dataclass(frozen=True)
class ContactParams(_Params):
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
LAYOUT_NAMES = ("test-track-3", "straight")


@dataclass(frozen=True)
class TrackParams(_Params):
    """Track excitation: design geometry (layout) and random irregularities.

    The irregularities are ERRI B176 spectra (REFERENCE.md section 5),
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
    #: where along the layout the car's centre starts [m]; [A] 100 m lead-in,
    #: so the trailing wheels start on track that exists
    start_x: float = 100.0

    def validate(self) -> None:
        check_choice("psd_vertical", self.psd_vertical, PSD_NAMES)
        check_choice("psd_crosslevel", self.psd_crosslevel, PSD_NAMES)
        check_positive("lambda_min", self.lambda_min)
        check_positive("lambda_max", self.lambda_max)
        _check(self.lambda_min < self.lambda_max, "lambda_min", self.lambda_min,
               f"< lambda_max = {self.lambda_max}")
        check_positive("dx", self.dx)
        _check(self.dx <= self.lambda_min / 4, "dx", self.dx,
               f"<= lambda_min/4 = {self.lambda_min / 4} (at least 4 points per shortest wave)")
        check_choice("layout", self.layout, LAYOUT_NAMES)
        check_nonnegative("start_x", self.start_x)


# --------------------------------------------------------------------------
# run settings
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class SolverParams(_Params):
    """Exudyn solver settings. The step is justified by the step-halving check
    (tests/test_fullcar.py::test_step_halving_changes_rms_less_than_half_percent) and
    the step study of docs/readme_performance.md."""

    #: time step [s]
    step: float = 1.0e-3
    #: spectral radius at infinity of generalized-alpha; [A] 0.8 damps the stiff
    #: contact/track modes (200-1500 Hz) and leaves the band below 80 Hz intact
    spectral_radius: float = 0.8
    #: Newton relative tolerance; 1e-6: two Newton iterations per step with a current
    #: Jacobian (3.7 at 1e-8), and the rms results change by < 2e-7 relative against 1e-8
    #: (benchmark, docs/readme_performance.md)
    newton_rel_tol: float = 1e-6
    #: reuse the Jacobian (modified Newton); the baseline is linear
    modified_newton: bool = True

    def validate(self) -> None:
        check_positive("step", self.step)
        _check(self.step <= 0.01, "step", self.step, "<= 0.01 s (the comfort band needs it)")
        _check(0 <= self.spectral_radius <= 1, "spectral_radius", self.spectral_radius,
               "in [0, 1]")
        check_positive("newton_rel_tol", self.newton_rel_tol)


@dataclass(frozen=True)
class RunSettings(_Params):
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
        check_positive("duration", self.duration)
        _check(isinstance(self.seed, int) and not isinstance(self.seed, bool) and self.seed >= 0,
               "seed", self.seed, "an integer >= 0")
        _check(0 < self.eval_fraction <= 1, "eval_fraction", self.eval_fraction, "in (0, 1]")
        _check(self.output_rate >= 200, "output_rate", self.output_rate, ">= 200 Hz")


@dataclass(frozen=True)
class ModelParams(_Params):
    """Everything that defines one full-car run (the unit of TOML files)."""

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    track_model: TrackModelParams = field(default_factory=TrackModelParams)
    contact: ContactParams = field(default_factory=ContactParams)
    track: TrackParams = field(default_factory=TrackParams)
    solver: SolverParams = field(default_factory=SolverParams)
    run: RunSettings = field(default_factory=RunSettings)


def read_toml(path: str | Path) -> dict:
    """The tables of a TOML file, with a one-line error for a missing or invalid file."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ParameterError(f"params file {str(path)!r} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"params file {str(path)!r} is not valid TOML: {exc}") from None


def load_toml(path: str | Path, base: ModelParams | None = None,
              data: dict | None = None) -> ModelParams:
    """Read a TOML file of overrides onto ``base`` (default: the embedded defaults).

    Tables are ``[vehicle]``, ``[track_model]``, ``[contact]``, ``[track]``,
    ``[solver]``, ``[run]``. An FDA table ``[fda]`` is read by :mod:`ngt_fullcar.fda`.
    ``data`` passes tables already read with :func:`read_toml`.
    """
    data = dict(read_toml(path) if data is None else data)
    data.pop("fda", None)
    return ModelParams.from_dict(data, base)


def save_toml(params: ModelParams, path: str | Path) -> None:
    """Write ``params`` as TOML (atomically)."""
    from .io import atomic_write_text
    atomic_write_text(Path(path), dumps_toml(params.to_dict()))
