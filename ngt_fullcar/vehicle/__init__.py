"""The vehicle as data (``Vehicle``): described once, read by two interpreters.

* ``ngt_fullcar.vehicle.description``: bodies, points, wheel inputs, sensors;
* ``ngt_fullcar.vehicle.elements``: the force-element kinds, one module each;
* ``ngt_fullcar.vehicle.ngt``: the NGT car's topology, from the parameters.

The linear model (``ngt_fullcar.linear.assemble``) and the Exudyn builder
(``ngt_fullcar.model.fullcar.build_vehicle``) both read a ``Vehicle``, each
with its own kinematics.
"""

from .description import (COORDS, GROUND, MODELS, Body, Point, Sensor, TrackInput, Vehicle,
                          WheelInput)
from .elements import (AntiRollBar, BumpStop, CurveLoad, FdaElement, ProfileContact, SpringDamper,
                       TrackModelB, WheelRailContact, WheelsetContact, YawDamper)
from .ngt import SIDES, StaticLoads, describe

__all__ = ["COORDS", "GROUND", "MODELS", "SIDES", "AntiRollBar", "Body", "BumpStop", "CurveLoad",
           "FdaElement", "Point", "ProfileContact", "Sensor", "SpringDamper", "StaticLoads", "TrackInput",
           "TrackModelB", "Vehicle", "WheelInput", "WheelRailContact", "WheelsetContact",
           "YawDamper", "describe"]
