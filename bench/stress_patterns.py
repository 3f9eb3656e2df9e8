"""The patterns of the pythonfmu stress harness (bench/stress_pythonfmu.py) and what one child
process does with one: load the five pythonfmu FMUs the way a host does, step them, end as the
pattern says, and return a report (a dict, printed as JSON by the harness's ``--child``).
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from orthoglide_control.sampling import SAMPLE_TIME  # communication step h [s] of every FMU

MISMATCH = 0.029  # distance of the plant's start from the trajectory's first point [m] (along x)
BOUNDARY_FORCE = 3000.0  # constant force on actuator 1 that drives the plant out of its workspace [N]
CONTROLLERS = ("CtcController", "GpcController", "RgpcController")
FIVE = ("TrajectoryGenerator", *CONTROLLERS, "OrthoglidePlant")


@dataclass(frozen=True)
class Pattern:
    """How one process uses the FMUs.

    Attributes
    ----------
    host : str
        ``fmpy`` (our FmuComponent in the process itself), or a host of ``orthoglide.interop.hosts``.
    sets : int
        Sets of the five FMUs, each extracted into its own folder (1 or 2).
    teardown : str
        ``free``: fmi2Terminate + fmi2FreeInstance of every instance; ``exit``: the process exits
        with every instance alive.
    start : str
        ``matched``: the plant starts at the trajectory's first point; ``mismatch``: 29 mm away.
    event : str
        ``none``, ``bad-parameter`` (a plant parameter out of its range: fmi2Error at
        initialisation), ``boundary`` (a constant force pushes the plant until it refuses a step at
        its workspace boundary), ``reset`` (fmi2Reset and a second run, then one instance freed and
        instantiated again from the same extraction).
    proxy : bool
        ecos only: every FMU in its own ``proxyfmu`` process.
    native : bool
        FMPy only: a native (C) CtcController from ``<fmus>/native/`` beside the pythonfmu FMUs,
        instantiated, initialised and stepped with the closing controller's inputs.
    """

    host: str = "fmpy"
    sets: int = 1
    teardown: str = "free"
    start: str = "mismatch"
    event: str = "none"
    proxy: bool = False
    native: bool = False


PATTERNS: dict[str, Pattern] = {
    "fmpy-1set-free-matched": Pattern(sets=1, teardown="free", start="matched"),
    "fmpy-1set-exit-mismatch": Pattern(sets=1, teardown="exit"),
    "fmpy-2sets-free-mismatch": Pattern(sets=2, teardown="free"),
    "fmpy-2sets-exit-mismatch": Pattern(sets=2, teardown="exit"),  # the exit abort's first reproducer
    "fmpy-2sets-exit-mismatch-native": Pattern(sets=2, teardown="exit", native=True),
    "fmpy-2sets-exit-matched": Pattern(sets=2, teardown="exit", start="matched"),
    "fmpy-bad-parameter-exit": Pattern(sets=1, teardown="exit", event="bad-parameter"),
    "fmpy-bad-parameter-free": Pattern(sets=1, teardown="free", event="bad-parameter"),
    "fmpy-boundary-exit": Pattern(sets=1, teardown="exit", event="boundary"),
    "fmpy-reset-exit": Pattern(sets=1, teardown="exit", event="reset"),
    "fmpy-reset-free": Pattern(sets=2, teardown="free", event="reset"),
    "ecos": Pattern(host="ecos"),
    "ecos-proxy": Pattern(host="ecos", proxy=True),
    "libcosim": Pattern(host="libcosim"),
    "fmpy-ssp": Pattern(host="fmpy-ssp"),
}


class _Set:
    """The five FMUs of one extraction, instantiated (FMPy through orchestration.FmuComponent)."""

    def __init__(self, fmus: Path, tag: str, reuse: bool):
        from orchestration import FmuComponent

        self.fmus, self.tag, self.reuse = fmus, tag, reuse
        self.parts = {name: FmuComponent(f"{name}{tag}", fmus / f"{name}.fmu", reuse_extraction=reuse)
                      for name in FIVE}
        for part in self.parts.values():
            part.instantiate()

    def initialize(self, start: str, event: str) -> list[str]:
        """Initialise every FMU; the plant at (or 29 mm from) the trajectory's first point."""
        from orchestration import FmuError

        plant = self.parts["OrthoglidePlant"]
        self.parts["TrajectoryGenerator"].initialize(0.0)
        self._place_plant(start)
        events = []
        if event == "bad-parameter":
            plant.set_parameters({"max_substep": 5.0})  # allowed: [1e-6, 0.1] s
        for name in CONTROLLERS:
            self.parts[name].initialize(0.0)
        try:
            plant.initialize(0.0)
        except FmuError as err:
            events.append(f"plant refused its parameters: {err.detail}")
        return events

    def _place_plant(self, start: str) -> None:
        """Start the (instantiated) plant at, or 29 mm from, the initialised trajectory's first point."""
        trajectory = self.parts["TrajectoryGenerator"]
        first = trajectory.get_real(trajectory.value_references(("x_ref", "y_ref", "z_ref")))
        offset = MISMATCH if start == "mismatch" else 0.0
        self.parts["OrthoglidePlant"].set_parameters({"initial_x": first[0] + offset, "initial_y": first[1],
                                                       "initial_z": first[2]})

    def run(self, steps: int, event: str, controller: str, t0: float = 0.0, beside=None) -> list[str]:
        """Close the loop trajectory -> ``controller`` -> plant for ``steps`` steps (the other two
        controllers, and the controller FMU ``beside`` if given, get the same inputs); return what
        went wrong (refused steps)."""
        from orchestration import FmuError

        p = dict(self.parts)
        if beside is not None:
            p[beside.name] = beside
        controllers = [n for n in p if n in CONTROLLERS or n == getattr(beside, "name", None)]
        preview = [f"q_ref_preview_{i}" for i in (1, 2, 3)]
        measured = [f"q_meas_{i}" for i in (1, 2, 3)] + [f"qd_meas_{i}" for i in (1, 2, 3)]
        forces = [f"force_{i}" for i in (1, 2, 3)]
        read_reference = p["TrajectoryGenerator"].real_reader(p["TrajectoryGenerator"].value_references(preview))
        read_plant = p["OrthoglidePlant"].real_reader(p["OrthoglidePlant"].value_references(measured))
        write_plant = p["OrthoglidePlant"].real_writer(p["OrthoglidePlant"].value_references(forces))
        writers = {n: p[n].real_writer(p[n].value_references(preview + measured)) for n in controllers}
        readers = {n: p[n].real_reader(p[n].value_references(forces)) for n in controllers}
        steppers = [part.stepper() for part in p.values()]
        self.largest_force = 0.0  # largest |Γ_i| the closing controller asked for [N]
        for k in range(steps):
            t = t0 + k * SAMPLE_TIME
            inputs = read_reference() + read_plant()
            for name in controllers:
                writers[name](inputs)
            try:  # a controller refuses to hand out a non-finite force (the uninitialised plant's q = 0)
                force = readers[controller]()
                for name in controllers:
                    if name != controller:
                        readers[name]()
            except FmuError as err:
                return [f"read refused at t = {t:.4f} s: {err.detail}"]
            self.largest_force = max(self.largest_force, *(abs(f) for f in force))
            write_plant([BOUNDARY_FORCE, 0.0, 0.0] if event == "boundary" else force)
            try:
                for step in steppers:
                    step(t, SAMPLE_TIME)
            except FmuError as err:
                return [f"step refused at t = {t:.4f} s: {err.detail}"]
        return []

    def reset(self, start: str) -> None:
        for part in self.parts.values():
            part.reset()
        self.initialize(start, "none")

    def reinstantiate(self, name: str, start: str) -> None:
        """Free ``name`` and instantiate it again from the same extracted folder."""
        from orchestration import FmuComponent

        self.parts[name].close()
        part = FmuComponent(f"{name}{self.tag}b", self.fmus / f"{name}.fmu", reuse_extraction=self.reuse)
        part.instantiate()
        self.parts[name] = part
        if name == "OrthoglidePlant":
            self._place_plant(start)  # the plant's start needs the trajectory's first point
        part.initialize(0.0)

    def free(self) -> None:
        for part in self.parts.values():
            part.close()


_ALIVE: list = []  # instances of an ``exit`` pattern stay referenced until the interpreter exits


def _native_controller(fmus: Path):
    """The native (C) CtcController of ``<fmus>/native/``, instantiated and initialised."""
    from orchestration import FmuComponent

    part = FmuComponent("CtcController_native", fmus / "native" / "CtcController.fmu")
    part.instantiate()
    part.initialize(0.0)
    return part


def run_fmpy(pattern: Pattern, fmus: Path, steps: int, seed: int) -> dict:
    controller = CONTROLLERS[seed % len(CONTROLLERS)]
    reuse = pattern.event == "reset"  # re-instantiation from the same folder (same library copy)
    if pattern.native and not (fmus / "native" / "CtcController.fmu").is_file():
        return {"unavailable": f"no native FMUs in {fmus / 'native'} (orthoglide build --flavour both)"}
    sets = [_Set(fmus, f"_{k}", reuse) for k in range(pattern.sets)]
    native = _native_controller(fmus) if pattern.native else None
    events = []
    for fmu_set in sets:
        events += fmu_set.initialize(pattern.start, pattern.event)
    for k, fmu_set in enumerate(sets):
        if pattern.event != "bad-parameter":  # the native FMU's time runs on with the first set only
            events += fmu_set.run(steps, pattern.event, controller, beside=native if k == 0 else None)
        else:
            events += fmu_set.run(2, pattern.event, controller)  # refused: the plant is not initialised
    if pattern.event == "reset":
        for fmu_set in sets:
            fmu_set.reset(pattern.start)
            events += fmu_set.run(steps // 2, "none", controller)
            fmu_set.reinstantiate("OrthoglidePlant", pattern.start)
            fmu_set.reinstantiate(controller, pattern.start)
            events += fmu_set.run(steps // 4, "none", controller)
    if pattern.teardown == "free":
        for fmu_set in sets:
            fmu_set.free()
    else:
        _ALIVE.extend([*sets, native])
    return {"controller": controller, "events": events,
            "largest_force_N": max(getattr(s, "largest_force", 0.0) for s in sets)}


def run_host_pattern(pattern: Pattern, fmus: Path, steps: int, seed: int) -> dict:
    """Export a short closed-loop SSP (plant 29 mm off for ``mismatch``) and run it in the host;
    a host that crashed is reported with its exit and output (the host runs in its own process)."""
    from orthoglide.interop.hosts import HostError, host_available, run_host
    from orthoglide.simulation.scenarios import Scenario, reference_trajectory
    from orthoglide.interop.ssp import export_ssp

    ok, reason = host_available(pattern.host)
    if not ok:
        return {"unavailable": reason}
    controller = ("ctc", "gpc", "rgpc")[seed % 3]
    scenario = Scenario(controller=controller, trajectory="triangle", max_acceleration=2.0, seed=seed,
                        stop_time=max(steps, 10) * SAMPLE_TIME, fmu_dir=str(fmus))
    if pattern.start == "mismatch":
        first = reference_trajectory(scenario).start_point
        scenario = scenario.replace(params={"plant.initial_x": float(first[0]) + MISMATCH})
    with tempfile.TemporaryDirectory(prefix="stress_ssp_") as tmp:
        ssp = export_ssp(scenario, Path(tmp) / "system.ssp", host=pattern.host)
        try:
            run = run_host(pattern.host, ssp, proxy=pattern.proxy, timeout=120)
        except HostError as err:
            return {"controller": controller, "host_error": err.message, "host_log": err.log[-4000:]}
    return {"controller": controller, "rows": int(len(run.data))}


def run_pattern(name: str, fmus: Path, steps: int, seed: int) -> dict:
    """Run the pattern ``name`` of :data:`PATTERNS` in this process; ``seed`` picks the controller."""
    pattern = PATTERNS[name]
    runner = run_fmpy if pattern.host == "fmpy" else run_host_pattern
    return runner(pattern, fmus, steps, seed)
