"""Exudyn builder of ``ngt_fullcar.vehicle.elements.FdaElement``, and its step work.

* ``fda_mode="native"``: the native element of ``ngt_fullcar.model.fda_native`` at its
  points on the network (the plunger a ``Mass1D``, its spring a connector to the bogie
  marker, its damper a connector with the quadratic pressure loss between the car-body
  marker and the plunger, both with exact point kinematics as the FMU path); a
  controlled cross-section adds a ``ngt_fullcar.model.fda_native.NativeController``
  task.
* ``fda_mode="fmu"``: its forces as generalized forces on the coordinates of the same
  points (``ngt_fullcar.model.fda_fmu_coupling.add_fmu_coordinate_loads``), driven
  by a ``ngt_fullcar.model.fda_fmu_coupling.FmuCoupling`` task.
* ``fda_mode="none"``: nothing (the conventional car).
"""

from __future__ import annotations

import numpy as np

from ...vehicle import FdaElement
from ..fda_fmu_coupling import FmuCoupling, add_fmu_coordinate_loads
from ..fda_native import NativeController, add_native_fda, is_controlled
from .base import BuildContext, StepTask


def axis_index(e: FdaElement) -> int:
    """0, 1 or 2: the global axis of the element (x, y or z)."""
    ax = [abs(float(c)) for c in e.axis]
    if sorted(ax) != [0.0, 0.0, 1.0]:
        raise NotImplementedError(f"{e.name}: an FDA along x, y or z only, not {e.axis}")
    return ax.index(1.0)


def build(ctx: BuildContext, e: FdaElement) -> None:
    axis = axis_index(e)
    if ctx.fda_mode == "none" and e.group != "secondary":
        raise ValueError(f"{e.name}: a {e.group} FDA needs fda_mode 'native' or 'fmu'")
    if axis != 2 and ctx.veh.model != "3d":
        raise NotImplementedError(f"{e.name}: the vertical model takes vertical FDAs only")
    pt = {"name": e.name, "car_local": ctx.local(e.car), "car_global": ctx.global_point(e.car),
          "bogie_body": ctx.body_of(e.bogie), "bogie_local": ctx.local(e.bogie),
          "bogie_global": ctx.global_point(e.bogie), "car_marker": ctx.marker(e.car),
          "bogie_marker": ctx.marker(e.bogie), "car_modal_row": ctx.modal_row(e.car),
          "car_static_offset": ctx.static_offset(e.car), "fda": e.fda, "axis": axis,
          "full": ctx.veh.model == "3d", "group": e.group}
    if axis == 2:
        car_row, bogie_row = ctx.row(e.car), ctx.row(e.bogie)
    else:
        car_row, bogie_row = ctx.rows(e.car)[axis], ctx.rows(e.bogie)[axis]
    pt["car_terms"] = ctx.net.terms(car_row)
    pt["bogie_terms"] = ctx.net.terms(bogie_row)
    ctx.model.fda_points.append(pt)
    if ctx.fda_mode == "native":
        ctx.model.fdas.append(add_native_fda(
            ctx.b, ctx.objects[ctx.body_of(e.car)], pt["car_local"], pt["car_global"],
            ctx.objects[pt["bogie_body"]], pt["bogie_local"], pt["bogie_global"], e.fda,
            ctx.symbolic, name=e.name, sensors=("damper_disp", "spring_force"),
            car_marker=pt["car_marker"], bogie_marker=pt["bogie_marker"], network=ctx.net,
            car_row=car_row, axis=axis))


def finish(ctx: BuildContext) -> None:
    """After the network is in the system: the FMU's coordinate loads."""
    if ctx.fda_mode == "fmu" and ctx.model.fda_points:
        ctx.model.fmu_vars = add_fmu_coordinate_loads(
            ctx.b, [(pt["car_terms"], pt["bogie_terms"]) for pt in ctx.model.fda_points])


class _DriverTask(StepTask):
    """An FMU coupling or a native controller, stepped once per Exudyn step.

    ``inner`` has ``initialize()``, ``series(t)`` and its step (``step_function()`` of
    the FMU coupling, which it knows only once initialized; ``step`` of the controller);
    the controller rewrites M_f(alpha) (``changes_mass``).
    """

    has_step = True

    def __init__(self, inner, changes_mass: bool):
        self.inner, self.changes_mass = inner, changes_mass

    def initialize(self) -> None:
        self.inner.initialize()

    def step_function(self):
        f = getattr(self.inner, "step_function", None)
        return f() if f is not None else self.inner.step

    def series(self, t_out) -> dict:
        return self.inner.series(t_out)

    def summary(self) -> dict:
        return {"fmu": self.inner.describe()} if isinstance(self.inner, FmuCoupling) else {}

    def close(self) -> None:
        if isinstance(self.inner, FmuCoupling):
            self.inner.close()


class _FixedAlphaTask(StepTask):
    """The active variant with the passive controller: alpha stays, no actuator power."""

    def __init__(self, alpha: float, n: int):
        self.alpha, self.n = alpha, n

    def series(self, t_out) -> dict:
        m = len(np.asarray(t_out))
        return {"fda_alpha": np.full((m, self.n), self.alpha),
                "fda_actuator_power": np.zeros((m, self.n))}


def tasks(model, fmu, step: float, n_steps: int, symbolic: bool) -> list[StepTask]:
    """The step work of the model's FDAs for one run (the FMU path: ``fmu`` or ours).

    Parameters
    ----------
    model : FullCarModel
        The built car (its ``fda_points``, ``fda_mode``, ``fdas``).
    fmu : path or None
        The FDA FMU of an ``fda_mode="fmu"`` run (None: ours).
    step : float
        The time step [s].
    n_steps : int
        Steps of the run.
    symbolic : bool
        Whether the model's user functions are symbolic.
    """
    pts = model.fda_points
    if not pts:
        return []
    if model.fda_mode == "fmu":
        return [_DriverTask(FmuCoupling.for_full_car(model, pts[0]["fda"], fmu, step, n_steps),
                            False)]
    # a controlled cross-section: the secondary FDAs only (ModelParams refuses an active
    # yaw or lateral FDA, and an active secondary FDA beside them)
    sec = [k for k, pt in enumerate(pts) if pt["group"] == "secondary"]
    if not sec:
        return []
    fda = pts[sec[0]]["fda"]
    if model.fda_mode == "native" and is_controlled(fda):
        return [_DriverTask(NativeController(model.mbs, [model.fdas[k] for k in sec], fda, step,
                                             n_steps, symbolic), True)]
    if model.fda_mode == "native" and fda.variant == "active":
        return [_FixedAlphaTask(fda.alpha, len(sec))]
    return []


def split_groups(series: dict, model) -> None:
    """Move the yaw and lateral FDAs' columns of the FDA series to ``yaw_fda_*`` and
    ``lateral_fda_*`` (in place): ``fda_*`` keeps the secondary FDAs' (n, 4)."""
    groups = [pt["group"] for pt in getattr(model, "fda_points", ())]
    if not groups or all(g == "secondary" for g in groups):
        return
    g = np.array(groups)
    for key in [k for k in series if k.startswith("fda_")]:
        a = series[key]
        if a.ndim != 2 or a.shape[1] != len(g):
            continue
        for grp in ("yaw", "lateral"):
            if np.any(g == grp):
                series[f"{grp}_{key}"] = a[:, g == grp]
        if np.any(g == "secondary"):
            series[key] = a[:, g == "secondary"]
        else:
            del series[key]
