"""What the element builders share: the build context and the pre-step task protocol."""

from __future__ import annotations

from ...vehicle import GROUND, Vehicle
from .._exu import ESYM, Builder, unique_prefix
from ..network import LinearNetwork


class StepTask:
    """Work an element kind does in every step of a run (the FMU coupling, a controller).

    The run (``ngt_fullcar.simulate.run``) calls, in this order: the constructor
    (before the system is assembled), ``initialize`` (after), ``step_function``
    (the function ``f(t_next)`` the pre-step calls once per step after the inputs are
    written; None: no step work), ``series`` and ``summary`` (after the solve),
    ``close`` (on every way out).
    """

    #: the task rewrites mass matrices during the run (the solver must not reuse them)
    changes_mass = False
    #: the task has a step function (known before the system is assembled)
    has_step = False

    def initialize(self) -> None:
        """After ``mbs.Assemble()``."""

    def step_function(self):
        """``f(t_next)`` for the pre-step, or None."""
        return None

    def series(self, t_out) -> dict:
        """Named series at the output times ``t_out``."""
        return {}

    def summary(self) -> dict:
        """Entries for the run's summary."""
        return {}

    def close(self) -> None:
        """Free what the task holds (on every way out of a run)."""


class BuildContext:
    """The state of a build: the Exudyn system, the linear network, bodies and markers.

    Parameters
    ----------
    veh : Vehicle
    params : ModelParams
    fda_mode : {"none", "native", "fmu"}
    symbolic : bool
        Symbolic (C++) user functions, or Python callbacks.
    """

    def __init__(self, veh: Vehicle, params, fda_mode: str, symbolic: bool):
        self.veh, self.params, self.fda_mode, self.symbolic = veh, params, fda_mode, symbolic
        self.b = Builder()
        self.mbs = self.b.mbs
        self.net = LinearNetwork()
        self.prefix = unique_prefix("ngt")
        self.objects: dict = {}          # body name -> Exudyn object
        self.nodes: dict = {}            # body name -> Exudyn node
        self.flex = None                 # FlexibleCarbody of the flexible body
        self.flex_body: str | None = None
        self.model = None                # the FullCarModel being built
        self.rails: dict = {}            # (track, side) -> (rail marker, its reference height)
        self.rail_nodes: dict = {}       # (track, side) -> the rail's Node1D
        self._markers: dict = {}

    def local(self, point: str):
        return list(self.veh.point(point).local)

    def body_of(self, point: str) -> str:
        return self.veh.point(point).body

    def on_flexible(self, point: str) -> bool:
        return self.flex is not None and self.body_of(point) == self.flex_body

    def marker(self, point: str) -> int:
        """The position marker at ``point`` (made once)."""
        if point not in self._markers:
            if self.body_of(point) == GROUND:
                self._markers[point] = self.b.ground_point(self.local(point))
            elif self.on_flexible(point):
                self._markers[point] = self.flex.marker(self.b, point)
            else:
                self._markers[point] = self.b.point(self.objects[self.body_of(point)],
                                                    self.local(point))
        return self._markers[point]

    def rows(self, point: str) -> tuple[dict, dict, dict]:
        """The point's (x, y, z) displacement rows on the linear network (a ground point: none)."""
        if self.body_of(point) == GROUND:
            return {}, {}, {}
        x, y, z = self.local(point)
        rx, ry, _ = self.net.rigid_rows(self.nodes[self.body_of(point)], (x, y, z))
        return rx, ry, self.row(point)

    def row(self, point: str) -> dict:
        """The point's height on the linear network (linearized kinematics, modal part)."""
        if self.body_of(point) == GROUND:
            return {}
        x, y, _ = self.local(point)
        row = self.net.rigid_row(self.nodes[self.body_of(point)], x, y)
        if self.on_flexible(point):
            o = self.net.node(self.flex.modal_node, self.flex.fe.n_modes)
            for i, a in enumerate(self.flex.z_row(point)):
                row[o + i] = float(a)
        return row

    def static_offset(self, point: str) -> float:
        """The point's static elastic deflection (a flexible car body starts sagged) [m]."""
        return self.flex.static_offset(point) if self.on_flexible(point) else 0.0

    def global_point(self, point: str) -> list:
        """The point's position at the start of the run [m]."""
        g = list(self.veh.global_point(point))
        g[2] += self.static_offset(point)
        return g

    def rail_height_vars(self, tag: str, with_rate: bool) -> tuple[str, str | None]:
        """The symbolic variables of a rail height (and its rate) under the wheel ``tag``.

        Recorded in ``model.var_names`` / ``model.rate_names``, the order of the run's
        rail-input columns (wheelset-major, left then right).
        """
        var = self.prefix + f"w{tag}"
        rate_var = self.prefix + f"dw{tag}" if with_rate else None
        for name in (var, rate_var):
            if name is not None:
                ESYM.variables.Add(name, 0.0)
                self.mbs.variables[name] = 0.0
        self.model.var_names.append(var)
        self.model.rate_names.append(rate_var)
        return var, rate_var

    def modal_row(self, point: str):
        return self.flex.z_row(point) if self.on_flexible(point) else None
