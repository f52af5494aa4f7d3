"""A Fluid Dynamic Absorber between a car-body point and a bogie point."""

from __future__ import annotations

from dataclasses import dataclass

from ...fda import FDAParams


@dataclass(frozen=True)
class FdaElement:
    """An FDA (docs/model/fda.md): its frame and fluid on ``car``, its plunger spring to ``bogie``.

    Parameters
    ----------
    name : str
        ``fda0`` .. ``fda3`` (the sensor prefix of the Exudyn element).
    tag : str
        The secondary point, ``FL``, ``FR``, ``RL``, ``RR`` (the linear model's names).
    car, bogie : str
        The points it joins.
    fda : FDAParams
    axis : tuple of 3 floats
        The element's axis (unit vector, track axes at rest): the plunger moves along it.
    group : str
        ``secondary`` (the study's FDA parallel to the vertical secondary suspension),
        ``yaw`` (in the yaw damper's place) or ``lateral`` (the lateral damper's): the
        series and summary keys of its stroke and force.
    c_linear : float, optional
        The linear model's equivalent damping of the quadratic loss [N s/m]; None: the
        linear system's frequency-dependent ``c_fda`` (the secondary FDAs' quasi-linear
        analysis). The Exudyn builder ignores it: Exudyn has the quadratic loss itself.
    """

    name: str
    tag: str
    car: str
    bogie: str
    fda: FDAParams
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    group: str = "secondary"
    c_linear: float | None = None
