"""The Exudyn builders of the element kinds of ``ngt_fullcar.vehicle.elements``.

One module per kind, each with ``build(ctx, element)`` (and, where the kind has work
after the linear network is in the system or in every step, ``finish(ctx)`` and
``tasks(model, ...)``). ``BUILDERS`` maps a kind to its module; the full-car
builder (``ngt_fullcar.model.fullcar.build_vehicle``) dispatches on it.
"""

from ...vehicle import (AntiRollBar, BumpStop, CurveLoad, FdaElement, ProfileContact, SpringDamper,
                        TrackModelB, WheelRailContact, WheelsetContact, YawDamper)
from . import (antiroll, bumpstop, contact, fda, loads, profile_contact, spring, track,
               wheelset_contact, yaw_damper)
from .base import BuildContext, StepTask

#: element kind -> its builder module
BUILDERS = {SpringDamper: spring, FdaElement: fda, TrackModelB: track, WheelRailContact: contact,
            WheelsetContact: wheelset_contact, YawDamper: yaw_damper, AntiRollBar: antiroll,
            BumpStop: bumpstop, CurveLoad: loads, ProfileContact: profile_contact}

__all__ = ["BUILDERS", "BuildContext", "StepTask"]
