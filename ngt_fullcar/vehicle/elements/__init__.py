"""The force-element kinds of a vehicle description, one module each.

Each kind is a frozen dataclass of its data (which points it joins, its parameters);
the interpreters know how to assemble it: the linear model
(``ngt_fullcar.linear.assembly``) and the Exudyn builder
(``ngt_fullcar.model.elements``), each with its own kinematics.
"""

from .antiroll import AntiRollBar
from .bumpstop import BumpStop
from .contact import WheelRailContact
from .fda import FdaElement
from .loads import CurveLoad
from .profile_contact import ProfileContact
from .spring import SpringDamper
from .track import TrackModelB
from .wheelset_contact import WheelsetContact
from .yaw_damper import YawDamper

__all__ = ["AntiRollBar", "BumpStop", "CurveLoad", "FdaElement", "ProfileContact", "SpringDamper",
           "TrackModelB", "WheelRailContact", "WheelsetContact", "YawDamper"]
