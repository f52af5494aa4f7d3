"""Small Exudyn building blocks shared by the full-car and quarter-car builders.

Exudyn's CamelCase API stays inside ``ngt_fullcar.model``. Conventions: global
z up; rigid bodies use Tait-Bryan xyz nodes (coordinates x, y, z, roll, pitch,
yaw); held coordinates are fixed with coordinate constraints to a ground node,
which is exact and cheap.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
import scipy.sparse
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (LoadCoordinate, LoadMassProportional, MarkerBodyMass,
                                  MarkerBodyPosition, MarkerNodeCoordinate, MarkerNodePosition,
                                  NodeRigidBodyRxyz, Node1D, NodePointGround, ObjectConnectorCartesianSpringDamper,
                                  ObjectConnectorCoordinate, ObjectGround, ObjectMass1D,
                                  ObjectRigidBody, SensorBody, SensorNode, SensorObject)

from ..constants import G_ACC
from ..errors import SimulationError

ESYM = exu.symbolic
OVT = exu.OutputVariableType

# rotation whose local x axis is global z: a Mass1D moving along global z
ROT_X_TO_Z = [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
#: rotations whose local x axis is global x, y, z (a Mass1D moving along that axis)
ROT_X_TO = ([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], ROT_X_TO_Z)

_uid = itertools.count()


def sparse_matrix(A) -> exu.MatrixContainer:
    """A constant matrix as sparse triplets for ``ObjectGenericODE2``.

    A *dense* GenericODE2 mass matrix whose size differs from the other bodies' local mass
    matrices makes Exudyn 1.13.6 reallocate its temporary matrix on every evaluation (the
    "large amount of memory allocations" warning); sparse triplets allocate nothing.
    """
    A = np.asarray(A, dtype=float).copy()
    A[np.abs(A) < 1e-14 * max(1.0, float(np.abs(A).max()))] = 0.0
    mc = exu.MatrixContainer()
    mc.SetWithSparseMatrix(scipy.sparse.csr_matrix(A), A.shape[0], A.shape[1], useDenseMatrix=False)
    return mc


def unique_prefix(stem: str) -> str:
    """A process-unique prefix for symbolic variables (they are global in Exudyn)."""
    return f"{stem}{next(_uid)}_"


@dataclass
class Builder:
    """Holds the Exudyn system and bookkeeping while a model is assembled."""

    sc: exu.SystemContainer = field(default_factory=exu.SystemContainer)
    mbs: object = None
    ground: int = -1
    ground_node: int = -1
    _ground_coord_marker: int = -1
    keep_alive: list = field(default_factory=list)  # symbolic functions must outlive the run
    sensors: dict = field(default_factory=dict)
    held: list = field(default_factory=list)        # (node, coordinate) fixed to ground

    def __post_init__(self):
        self.mbs = self.sc.AddSystem()
        self.ground = self.mbs.AddObject(ObjectGround())
        self.ground_node = self.mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
        self._ground_coord_marker = self.mbs.AddMarker(
            MarkerNodeCoordinate(nodeNumber=self.ground_node, coordinate=0))

    # bodies ---------------------------------------------------------------
    def rigid_body(self, mass: float, i_roll: float, i_pitch: float, position,
                   free: tuple[str, ...], gravity: bool = True, i_yaw: float | None = None,
                   constrained: tuple[str, ...] = ("yaw",)) -> tuple[int, int]:
        """A rigid body at ``position`` whose coordinates not in ``free`` are held.

        ``free`` names the free coordinates among x, y, z, roll, pitch, yaw. Of the held
        ones only those in ``constrained`` get a coordinate constraint; the others carry
        no force in this vertical model (z-only force elements, body references at the
        centres of mass), so they stay exactly at zero by themselves and are only recorded
        as held (for the eigen analysis). The yaw of a body that rolls *and* pitches must be
        constrained: roll and pitch together couple into yaw.
        Returns (object index, node index).

        Parameters
        ----------
        mass : float
            The body's mass [kg].
        i_roll, i_pitch : float
            Its moments of inertia about x and y at the centre of mass [kg m^2].
        position : sequence of 3 float
            The reference position of the centre of mass (the node) [m].
        free : tuple of str
            The free coordinates among x, y, z, roll, pitch, yaw; the others are held.
        gravity : bool
            Add the gravity load (mass-proportional, -z).
        i_yaw : float, optional
            Moment of inertia about z [kg m^2] (None: ``i_roll + i_pitch``).
        constrained : tuple of str
            The held coordinates that get a coordinate constraint to ground.
        """
        node = self.mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=list(position) + [0, 0, 0]))
        i_yaw = i_yaw if i_yaw is not None else i_roll + i_pitch  # held; any positive value
        body = self.mbs.AddObject(ObjectRigidBody(
            mass=mass, inertia=[i_roll, i_pitch, i_yaw, 0, 0, 0], nodeNumber=node))
        for k, name in enumerate(("x", "y", "z", "roll", "pitch", "yaw")):
            if name not in free:
                self.hold(node, k, constrain=name in constrained)
        if gravity:
            mm = self.mbs.AddMarker(MarkerBodyMass(bodyNumber=body))
            self.mbs.AddLoad(LoadMassProportional(markerNumber=mm, loadVector=[0, 0, -G_ACC]))
        return body, node

    def vertical_mass(self, mass: float, position, gravity: bool = True,
                      axis: int = 2) -> tuple[int, int]:
        """A point mass moving along global z only (Mass1D); returns (object, node).

        Parameters
        ----------
        mass : float
            The point mass [kg].
        position : sequence of 3 float
            Its reference position [m].
        gravity : bool
            Add its weight as a coordinate load (only along z and for a positive mass).
        axis : int
            2: along global z; 0 or 1: along global x or y instead (no gravity load then).
        """
        node = self.mbs.AddNode(Node1D(referenceCoordinates=[0.0]))
        body = self.mbs.AddObject(ObjectMass1D(mass=mass, nodeNumber=node,
                                               referencePosition=list(position),
                                               referenceRotation=ROT_X_TO[axis]))
        gravity = gravity and axis == 2
        if gravity and mass > 0:
            mc = self.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
            self.mbs.AddLoad(LoadCoordinate(markerNumber=mc, load=-mass * G_ACC))
        return body, node

    def hold(self, node: int, coordinate: int, constrain: bool = True) -> int:
        """Fix one node coordinate at its reference value (coordinate constraint).

        ``constrain=False`` only records it as held (for the eigen analysis), for a
        coordinate on which no force acts. Returns the constraint index, or -1.

        Parameters
        ----------
        node : int
            The node index.
        coordinate : int
            The index of the coordinate in the node.
        constrain : bool
            Add the coordinate constraint to ground (False: only record it as held).
        """
        self.held.append((node, coordinate))
        if not constrain:
            return -1
        m = self.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
        return self.mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[self._ground_coord_marker, m]))

    def point(self, body: int, local) -> int:
        """Position marker at a body-fixed point."""
        return self.mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=list(local)))

    def ground_point(self, position) -> int:
        return self.mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.ground, localPosition=list(position)))

    def node_point(self, node: int) -> int:
        return self.mbs.AddMarker(MarkerNodePosition(nodeNumber=node))

    # force elements ---------------------------------------------------------
    def vertical_spring(self, m_lower: int, m_upper: int, k: float, c: float, preload: float,
                        dz0: float, user_function=None, axis: int = 2) -> int:
        """Vertical spring-damper between two points; ``preload`` [N] compresses it at ``dz0``.

        ``dz0`` is the initial z(upper) - z(lower). The force on the upper point is
        preload - k (dz - dz0) - c dz'. Only the z direction carries force, so the
        element acts vertically for any horizontal offset of the points.

        Parameters
        ----------
        m_lower, m_upper : int
            Position markers of the lower and upper point.
        k : float
            Stiffness [N/m].
        c : float
            Damping coefficient [N s/m].
        preload : float
            The force at ``dz0`` [N] (positive: compression).
        dz0 : float
            The initial z(upper) - z(lower) [m].
        user_function : callable, optional
            A ``springForceUserFunction`` replacing Exudyn's built-in law.
        axis : int
            2: along global z; 0 or 1: along global x or y instead.
        """
        offset = dz0 + (preload / k if k > 0 else 0.0)
        kw = {}
        if user_function is not None:
            kw["springForceUserFunction"] = user_function
        e = [0.0, 0.0, 0.0]
        kk, cc, oo = list(e), list(e), list(e)
        kk[axis], cc[axis], oo[axis] = k, c, offset
        return self.mbs.AddObject(ObjectConnectorCartesianSpringDamper(
            markerNumbers=[m_lower, m_upper], stiffness=kk, damping=cc, offset=oo, **kw))

    # sensors ------------------------------------------------------------------
    def sensor_body(self, name: str, body: int, local, ovt) -> None:
        """Store a body sensor at a body-fixed point under ``name`` in ``sensors``.

        Parameters
        ----------
        name : str
            The key in ``sensors``.
        body : int
            The body index.
        local : sequence of 3 float
            The body-fixed point [m].
        ovt : exudyn.OutputVariableType
            The measured quantity.
        """
        self.sensors[name] = self.mbs.AddSensor(SensorBody(
            bodyNumber=body, localPosition=list(local), outputVariableType=ovt,
            storeInternal=True, writeToFile=False))

    def sensor_node(self, name: str, node: int, ovt) -> None:
        """Store a node sensor under ``name`` in ``sensors``.

        Parameters
        ----------
        name : str
            The key in ``sensors``.
        node : int
            The node index.
        ovt : exudyn.OutputVariableType
            The measured quantity.
        """
        self.sensors[name] = self.mbs.AddSensor(SensorNode(
            nodeNumber=node, outputVariableType=ovt, storeInternal=True, writeToFile=False))

    def sensor_object(self, name: str, obj: int, ovt) -> None:
        """Store an object sensor under ``name`` in ``sensors``.

        Parameters
        ----------
        name : str
            The key in ``sensors``.
        obj : int
            The object index.
        ovt : exudyn.OutputVariableType
            The measured quantity.
        """
        self.sensors[name] = self.mbs.AddSensor(SensorObject(
            objectNumber=obj, outputVariableType=ovt, storeInternal=True, writeToFile=False))

    def stored(self, name: str) -> np.ndarray:
        """Stored sensor data: column 0 time, then the components."""
        return np.asarray(self.mbs.GetSensorStoredData(self.sensors[name]))


def displacement_input_law(b: Builder, var: str, rate_var: str | None, symbolic: bool):
    """Spring force with the input displacement ``var`` (rail height, road profile) in series.

    Marker 0 is the rail (sleeper) point, marker 1 the wheel point. Exudyn passes
    ``displacement`` = p1 - p0 - offset, so the built-in law is f = k d + c d';
    a rail raised by w compresses the spring by w: f = k (d - w) + c (d' - w').

    Parameters
    ----------
    b : Builder
        The model being built (a symbolic function is kept alive in ``b.keep_alive``).
    var : str
        Name of the variable holding the input displacement w [m].
    rate_var : str or None
        Name of the variable holding its rate w' [m/s] (None: no damping force).
    symbolic : bool
        True: a symbolic user function reading Exudyn symbolic variables; False: a Python
        function reading ``mbs.variables``.
    """
    if symbolic:
        def uf(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            w = ESYM.variables.Get(var)
            fz = stiffness[2] * (displacement[2] - w)
            if rate_var is not None:
                fz = fz + damping[2] * (velocity[2] - ESYM.variables.Get(rate_var))
            return [0, 0, fz]
        func = CreateSymbolicUserFunction(b.mbs, uf, "springForceUserFunction",
                                          itemTypeName="ObjectConnectorCartesianSpringDamper")
        b.keep_alive.append(func)
        return func

    def uf_py(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        w = mbs.variables[var]
        fz = stiffness[2] * (displacement[2] - w)
        if rate_var is not None:
            fz += damping[2] * (velocity[2] - mbs.variables[rate_var])
        return [0.0, 0.0, fz]
    return uf_py


class InputFeeder:
    """The pre-step function of a run: sampled inputs into symbolic variables, once per step.

    Symbolic user functions cannot index a table, so the run writes the inputs of
    each step (rail heights, their rates, a road profile) into Exudyn symbolic
    variables before the step is solved; the C++ user functions read them. Exudyn
    passes the END time of the step being solved; the row of that time is written.

    The inputs come in blocks of ``BLOCK`` steps from ``source(k0, k1)``, so a run
    holds one block, not the whole table, whatever its duration. The function is called
    about 1e5 times per run, so it is generated with the setters unrolled (one bound
    ``SetValue`` per variable, no loop): that halves its cost.

    Parameters
    ----------
    names : list of str
        Symbolic variable names (created with ``ESYM.variables.Add``).
    source : callable or array
        ``source(k0, k1)`` -> array (k1 - k0, len(names)) of the inputs of steps k0 .. k1-1
        on t_k = k h; or the whole (n_steps + 1, len(names)) table.
    n_steps : int
        The last step index (the table has n_steps + 1 rows).
    step : float
        Time step h [s].
    symbolic : bool
        False also writes ``mbs.variables`` for Python user functions.
    hook : callable, optional
        ``hook(t)`` called after the inputs are written (the FMU coupling).
    jacobian_every : int
        Signal a Jacobian update every so many steps (0: never).
    progress : callable, optional
        ``progress(k)`` called every 1000 steps (a progress bar).
    stop : list of one bool, optional
        When ``stop[0]`` turns True (an interrupt), the function returns False and Exudyn
        ends the simulation after the current step.
    """

    #: steps per block of inputs
    BLOCK = 2000

    def __init__(self, names, source, n_steps: int, step: float, symbolic: bool = True,
                 hook=None, jacobian_every: int = 0, progress=None, stop=None):
        self.names = list(names)
        if not callable(source):
            table = np.asarray(source, dtype=float)
            if table.ndim != 2 or table.shape[1] != len(names):
                raise ValueError(f"table must have shape (n, {len(names)}), not {table.shape}")
            source = (lambda k0, k1, tab=table: tab[k0:k1])
        self.source = source
        self.n = int(n_steps)
        self.inv_h = 1.0 / step
        self.symbolic = symbolic
        # bound setters of the symbolic variables: no name lookup per step
        self.setters = [ESYM.variables.Get(n).SetValue for n in self.names]
        self.hook, self.jacobian_every, self.progress = hook, int(jacobian_every), progress
        self.stop = stop if stop is not None else [False]
        self.rows: list = []        # the current block as Python floats (no numpy scalars)
        self.current: list = [None]  # the row of the step being solved (for step tasks)
        self.start = [0]            # its first step
        self._fill(0)
        self.function = self._generate()

    def _fill(self, k: int) -> None:
        k0 = max(0, min(k, self.n))
        block = np.asarray(self.source(k0, min(k0 + self.BLOCK, self.n + 1)), dtype=float)
        if block.ndim != 2 or block.shape[1] != len(self.names) or block.shape[0] < 1:
            raise ValueError(f"input block of steps {k0}.. has shape {block.shape}")
        if not np.all(np.isfinite(block)):
            bad = k0 + int(np.argmax(~np.all(np.isfinite(block), axis=1)))
            raise SimulationError(f"the inputs are not finite at t = {bad / self.inv_h:.4f} s")
        self.rows[:] = block.tolist()
        self.start[0] = k0

    def _generate(self):
        m = len(self.setters)
        env = {f"s{i}": f for i, f in enumerate(self.setters)}
        env.update(rows=self.rows, start=self.start, fill=self._fill, n=self.n,
                   inv_h=self.inv_h, hook=self.hook, progress=self.progress, names=self.names,
                   stop=self.stop, cur=self.current)
        body = ["def pre_step(mbs, t):", "    if stop[0]:", "        return False",
                "    k = int(t * inv_h + 0.5)", "    if k > n:",
                "        k = n", "    j = k - start[0]", "    if j < 0 or j >= len(rows):",
                "        fill(k)", "        j = k - start[0]", "    r = rows[j]", "    cur[0] = r"]
        body += [f"    s{i}(r[{i}])" for i in range(m)]
        if not self.symbolic:
            body += [f"    mbs.variables[names[{i}]] = r[{i}]" for i in range(m)]
        if self.hook is not None:
            body.append("    hook(t)")
        if self.jacobian_every:
            body += [f"    if k % {self.jacobian_every} == 0:",
                     "        mbs.solverSignalJacobianUpdate = True"]
        if self.progress is not None:
            body += ["    if k % 1000 == 0:", "        progress(k)"]
        body.append("    return True")
        exec("\n".join(body), env)  # noqa: S102 - generated from the fixed template above
        self._env = env
        return env["pre_step"]

    def set_hook(self, hook) -> None:
        """Replace the hook the generated function calls (one given at construction).

        The FMU coupling generates its own step function only once the system is
        assembled, after the pre-step function was installed.
        """
        if self.hook is None:
            raise ValueError("set_hook needs an InputFeeder constructed with a hook")
        self.hook = self._env["hook"] = hook

    def write(self, k: int, mbs=None) -> None:
        """Write the inputs of step ``k`` into the variables."""
        j = k - self.start[0]
        if j < 0 or j >= len(self.rows):
            self._fill(k)
            j = k - self.start[0]
        row = self.rows[j]
        self.current[0] = row
        for setter, val in zip(self.setters, row):
            setter(val)
        if not self.symbolic and mbs is not None:
            for name, val in zip(self.names, row):
                mbs.variables[name] = val

    def __call__(self, mbs, t) -> bool:
        return self.function(mbs, t)

    def install(self, mbs) -> None:
        """Write step 0 and register the generated function as the pre-step function."""
        self.write(0, mbs)
        mbs.SetPreStepUserFunction(self.function)


class BuiltModel:
    """Mixin for a built model holding a ``builder``: its Exudyn system at hand."""

    @property
    def mbs(self):
        return self.builder.mbs

    @property
    def sc(self):
        return self.builder.sc

    def release(self) -> None:
        """Free the Exudyn system now.

        The pre-step function (and the FMU or controller hook it calls) refers back to
        the system, and the system holds the Python function: a cycle through C++ that
        Python's garbage collector cannot see. Without this, every run leaves its system
        with the stored sensor data behind (~9 MB per 10 s simulated), and a worker that
        runs hundreds of runs grows by gigabytes. The model is unusable afterwards.
        """
        self.mbs.SetPreStepUserFunction(0)
        self.sc.Reset()


def simulation_settings(step: float, end_time: float, spectral_radius: float,
                        newton_rel_tol: float, modified_newton: bool,
                        output_period: float) -> exu.SimulationSettings:
    """Generalized-alpha settings used by every run (single thread, no files).

    Parameters
    ----------
    step, end_time : float
        The fixed time step and the end time [s].
    spectral_radius : float
        The generalized-alpha spectral radius at infinity.
    newton_rel_tol : float
        The Newton relative tolerance.
    modified_newton : bool
        Use modified Newton (Jacobian updated only when needed).
    output_period : float
        The sensors' write period [s].
    """
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime = end_time
    ti.numberOfSteps = int(round(end_time / step))
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.newton.relativeTolerance = newton_rel_tol
    # Exudyn scales the residual by about 1/(beta h^2): round-off of the large static
    # preloads reaches 1e-6 there, so a tighter absolute goal can never be met at rest
    ti.newton.absoluteTolerance = 1e-4
    ti.newton.useModifiedNewton = modified_newton
    # update the Jacobian when modified Newton contracts worse than 0.01 per iteration: the
    # tangent of the quadratic FDA damper (2 C_q |v|) dominates the plunger rows and changes
    # all the time; with the default 0.5 the stale Jacobian costs ~6 iterations per step
    ti.newton.modifiedNewtonContractivity = 0.01
    ti.adaptiveStep = False  # a fixed grid keeps the sampled track exact and the output uniform
    ss.parallel.numberOfThreads = 1  # 2 threads gave wrong results with symbolic user functions
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = output_period
    return ss


def eigen_modes(b: Builder):
    """Undamped eigenfrequencies [Hz] and mode shapes of the assembled system.

    Exudyn linearizes the ODE2 system about the initial state (mass matrix and
    numerically differentiated stiffness); the held coordinates are removed, so
    only coordinate constraints to ground may be present (the baseline car).

    Returns
    -------
    freq_hz : (m,) array, sorted
    shapes : (n_ode2, m) array, zero on held coordinates
    free : list of the free ODE2 indices
    """
    mbs = b.mbs
    held = sorted(mbs.GetNodeODE2Index(n) + c for n, c in b.held)
    ss = exu.SimulationSettings()
    n = mbs.systemData.ODE2Size()
    free = [i for i in range(n) if i not in set(held)]
    # numberOfEigenvalues must be given: Exudyn 1.13.6 drops the vectors for 0 ("all")
    w2, shapes = mbs.ComputeODE2Eigenvalues(ss, constrainedCoordinates=held,
                                            numberOfEigenvalues=len(free),
                                            ignoreAlgebraicEquations=True, useAbsoluteValues=False)
    return np.sqrt(np.abs(w2)) / (2 * np.pi), np.asarray(shapes), free


def symbolic_generic_force(b: Builder, function, n: int):
    """A symbolic ``forceUserFunction`` of an ``ObjectGenericODE2`` over ``n`` coordinates.

    Exudyn 1.13.6's converter records a user function with vector arguments of length 0,
    so indexing ``q[i]`` fails while recording; here the arguments are recorded with
    their real length ``n``. ``function(mbs, t, itemNumber, q, q_t)`` returns the
    generalized forces (a list of ``n`` expressions) that act on the coordinates, in
    ``M q'' + ... = f``. The expression tree is evaluated in C++ in every residual.

    Parameters
    ----------
    b : Builder
        The model being built (the recorded function is kept alive in ``b.keep_alive``).
    function : callable
        ``function(mbs, t, itemNumber, q, q_t)`` -> list of ``n`` symbolic expressions.
    n : int
        The number of coordinates of the ``ObjectGenericODE2``.
    """
    rec = ESYM.GetRecording()
    ESYM.SetRecording(True)
    try:
        args = {"mbs": b.mbs, "t": ESYM.Real("t", 0.0), "itemNumber": ESYM.Real("itemNumber", 0),
                "q": ESYM.Vector("q", [0.0] * n), "q_t": ESYM.Vector("q_t", [0.0] * n)}
        ret = function(**args)
    finally:
        ESYM.SetRecording(rec)
    if isinstance(ret, list):
        ret = ESYM.Vector(ret)
    spec = {"functionName": function.__name__, "argList": list(args.values()),
            "argTypeList": ["MainSystem", "Real", "Index", "StdVector", "StdVector"],
            "returnValue": ret, "returnType": "StdVector"}
    func = ESYM.UserFunction()
    func.SetUserFunctionFromDict(b.mbs, spec, "forceUserFunction", None, "ObjectGenericODE2")
    b.keep_alive.append((func, args, ret))
    return func
