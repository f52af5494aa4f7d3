"""Wheel and rail profiles and their contact geometry.

* ``.wheel``: the S1002 wheel (EN 13715) and wheel profiles read from CSV;
* ``.rail``: the 60E1 rail (EN 13674-1) and rail profiles read from CSV;
* ``.geometry``: the contact of a wheelset on its two rails as functions of its
  lateral displacement (rolling radii, contact angles and positions, the wheelset's
  roll, the jump to flange contact);
* ``.conicity``: the equivalent conicity against the amplitude (EN 15302).

Lengths are in millimetres inside the profile tables (as the standards draw them) and in
metres at the interfaces that leave this package.
"""

from .conicity import equivalent_conicity, kinematic_wavelength_conicity
from .geometry import ContactGeometry, ContactTable, contact_table
from .rail import RailProfile, read_rail_csv, rail_60e1
from .wheel import WheelProfile, read_wheel_csv, s1002, wheel_s1002

__all__ = ["ContactGeometry", "ContactTable", "RailProfile", "WheelProfile", "contact_table",
           "equivalent_conicity", "kinematic_wavelength_conicity", "rail_60e1", "read_rail_csv",
           "read_wheel_csv", "s1002", "wheel_s1002"]
