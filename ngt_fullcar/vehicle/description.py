"""The vehicle as data: bodies, points, force elements, wheel inputs and sensors.

A ``Vehicle`` is a frozen description that two interpreters read, each with its
own kinematics, so that one checks the other:

* the linear model (``ngt_fullcar.linear.assemble``): rows of linearized point
  kinematics, constant M, C, K;
* the Exudyn builder (``ngt_fullcar.model.fullcar.build_vehicle``): Tait-Bryan
  nodes, markers at the points, connectors and the linear network.

Conventions (docs/architecture.md): x forward, y left, z up; SI; a body's point is
given in the body's axes from its reference point (its centre of mass); angles follow
the right-hand rule (roll about x, pitch about y, yaw about z).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

#: the six coordinates of a rigid body, in the order of an Exudyn Tait-Bryan node
COORDS = ("x", "y", "z", "roll", "pitch", "yaw")
#: the interpretations of the car: the vertical model of the study, or the car in 3-D
MODELS = ("vertical", "3d")
#: the body name of points fixed in the track's frame (a point's local = its position)
GROUND = "ground"


@dataclass(frozen=True)
class Body:
    """A rigid body (or the rigid frame of a flexible one).

    Parameters
    ----------
    name : str
        ``carbody``, ``bogie1``, ``ws1``, ...
    kind : str
        ``carbody``, ``bogie`` or ``wheelset`` (what the modes are classified by).
    mass : float
        [kg]
    inertia : tuple of 3 floats
        About the body's x, y, z axes through the centre of mass [kg m^2].
    position : tuple of 3 floats
        Reference position of the centre of mass [m].
    free : tuple of str
        The free coordinates, from ``COORDS``, in the order the linear model numbers
        them; the others are held at their reference.
    flexible : object, optional
        The elastic modes of a flexible car body (``ngt_fullcar.carbody.CarbodyFE``):
        each of its points then also moves by the modal deflection.
    """

    name: str
    kind: str
    mass: float
    inertia: tuple[float, float, float]
    position: tuple[float, float, float]
    free: tuple[str, ...]
    flexible: Any = None

    def __post_init__(self):
        bad = [c for c in self.free if c not in COORDS]
        if bad:
            raise ValueError(f"body {self.name}: unknown coordinates {bad}")


@dataclass(frozen=True)
class Point:
    """A named attachment point on a body, in the body's axes from its reference point [m]."""

    name: str
    body: str
    local: tuple[float, float, float]


@dataclass(frozen=True)
class WheelInput:
    """The rail under one wheel: where it acts and its column in the rail-input table.

    ``x`` is the wheel's position along the car (it sees the track point s = v t + x),
    ``y`` the lateral position of its contact point, ``side`` +1 left, -1 right.
    """

    name: str
    wheelset: str
    side: float
    x: float
    y: float


@dataclass(frozen=True)
class TrackInput:
    """The lateral position of the track under one wheelset (the car in 3-D).

    Its rail-input columns: the lateral position y_r of the track centre line in the
    car's frame (alignment irregularity and the curve's versine) [m]. ``x`` is the
    wheelset's position along the car.
    """

    name: str
    wheelset: str
    x: float


@dataclass(frozen=True)
class Sensor:
    """A measured quantity of a run.

    ``kind`` ``floor``: an accelerometer on the car-body floor at ``point``; its series
    are ``acc_{axis}_{position}`` for each of ``axes`` and the summary reports them under
    ``position`` (``front``, ``centre``, ``rear``).
    """

    name: str
    kind: str
    point: str
    position: str
    axes: tuple[str, ...] = ("z",)


@dataclass(frozen=True)
class Vehicle:
    """The whole car as data: what both interpreters read.

    ``elements`` are in assembly order; each is an instance of one of the kinds of
    ``ngt_fullcar.vehicle.elements``.
    """

    name: str
    model: str
    bodies: tuple[Body, ...]
    points: tuple[Point, ...]
    elements: tuple
    inputs: tuple[WheelInput, ...]
    sensors: tuple[Sensor, ...]
    #: the floor points along the car (x from the car-body centre, rear to front) [m]
    floor_x_along: tuple[float, ...] = ()
    #: the floor height above the car body's centre of mass [m]
    floor_height: float = 0.0
    meta: dict = field(default_factory=dict, compare=False)
    #: the lateral track inputs per wheelset (the car in 3-D)
    track_inputs: tuple[TrackInput, ...] = ()
    #: the running speed the description was made for [m/s] (its creep forces need it)
    speed: float | None = None

    def __post_init__(self):
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            raise ValueError("body names must be unique")
        pts = [p.name for p in self.points]
        if len(set(pts)) != len(pts):
            raise ValueError("point names must be unique")
        for p in self.points:
            if p.body not in names and p.body != GROUND:
                raise ValueError(f"point {p.name} is on an unknown body {p.body}")

    def body(self, name: str) -> Body:
        """The body called ``name``."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)

    def point(self, name: str) -> Point:
        """The point called ``name``."""
        for p in self.points:
            if p.name == name:
                return p
        raise KeyError(name)

    def of_kind(self, cls) -> list:
        """The elements that are instances of ``cls``, in assembly order."""
        return [e for e in self.elements if isinstance(e, cls)]

    @property
    def carbody(self) -> Body | None:
        """The car body (None for a description without one, e.g. a single wheelset)."""
        return next((b for b in self.bodies if b.kind == "carbody"), None)

    @property
    def floor_sensors(self) -> list[Sensor]:
        return [s for s in self.sensors if s.kind == "floor"]

    @property
    def positions(self) -> tuple[str, ...]:
        """The summary positions of the floor sensors, in their order."""
        return tuple(s.position for s in self.floor_sensors)

    def global_point(self, name: str) -> tuple[float, float, float]:
        """A point's position in the reference configuration (bodies unrotated) [m]."""
        p = self.point(name)
        if p.body == GROUND:
            return tuple(float(c) for c in p.local)
        b = self.body(p.body)
        return tuple(float(b.position[i] + p.local[i]) for i in range(3))
