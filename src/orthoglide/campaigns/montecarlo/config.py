"""The settings of a Monte Carlo campaign (:class:`MonteCarloConfig`), their checks and the
campaign's errors; every message names the setting, its value and what is allowed."""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

from .draws import PARAMETER_RANGES, Sample, draw_sample
from ...errors import MonteCarloError, ClusterError, SchedulerLost

__all__ = ["METRICS", "TRACKING_TRAJECTORIES", "DEFAULT_OUT", "MonteCarloConfig", "MonteCarloError",
           "ClusterError", "SchedulerLost", "CampaignInterrupted", "check_scheduler_address", "parse_range"]


#: Metrics of one (sample, controller), in the column order of ``samples.csv``.
METRICS = ("rmse_m", "max_error_m", "force_noise_rms_N", "force_peak_N", "load_peak_error_m",
           "load_settling_time_s")
TRACKING_TRAJECTORIES = ("triangle", "circle")
DEFAULT_OUT = "results/montecarlo"
_SCHEDULER = re.compile(r"^(?P<scheme>tcp|tls)://(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(?P<port>\d+)$")


class CampaignInterrupted(KeyboardInterrupt):
    """The campaign was stopped by a signal (SIGINT, SIGTERM); ``signal`` is its number."""

    def __init__(self, signal: int, name: str):
        super().__init__(name)
        self.signal, self.name = signal, name


@dataclass(frozen=True)
class MonteCarloConfig:
    """Settings of a campaign.

    Attributes
    ----------
    samples : int
        Number of drawn plants N (>= 1).
    controllers : sequence of str
        Controllers run on every plant (``ctc``, ``gpc``, ``rgpc``).
    trajectory : str
        Tracking figure, ``triangle`` or ``circle``.
    max_acceleration : float
        Peak platform acceleration of the figure [m/s²].
    size : float
        Triangle edge / circle diameter [m].
    seed : int
        Seed of every draw (parameters and sensor-noise seeds).
    noise_variance : float
        Position-sensor noise variance of the noisy tracking run [m²].
    load_mass, load_time, load_stop_time : float
        Step load on the platform [kg], its time [s] and the end of the load run [s].
    ranges : mapping
        Plant parameter -> (low, high) of its uniform draw.
    overrides : mapping
        Sample index -> plant parameter values replacing the drawn ones (what-if studies, tests).
    fmu_dir : str
        Folder of the built FMUs (on the client).
    """

    samples: int
    controllers: Sequence[str] = ("ctc", "gpc", "rgpc")
    trajectory: str = "triangle"
    max_acceleration: float = 5.0
    size: float = 0.05
    seed: int = 0
    noise_variance: float = 1e-9
    load_mass: float = 1.0
    load_time: float = 0.1
    load_stop_time: float = 0.6
    ranges: Mapping[str, tuple[float, float]] = field(default_factory=lambda: dict(PARAMETER_RANGES))
    overrides: Mapping[int, Mapping[str, float]] = field(default_factory=dict)
    fmu_dir: str = "fmus"

    def validate(self) -> None:
        """Raise :class:`MonteCarloError` naming the first invalid setting."""
        from ...simulation.scenarios import CONTROLLER_FMUS

        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or self.samples < 1:
            raise MonteCarloError(f"--samples = {self.samples!r} must be an integer >= 1")
        if not self.controllers:
            raise MonteCarloError("--controllers is empty; allowed: " + ", ".join(CONTROLLER_FMUS))
        unknown = [c for c in self.controllers if c not in CONTROLLER_FMUS]
        if unknown:
            raise MonteCarloError(f"--controllers: unknown controller(s) {', '.join(map(repr, unknown))}; "
                                  f"allowed: {', '.join(CONTROLLER_FMUS)}")
        if len(set(self.controllers)) != len(self.controllers):
            raise MonteCarloError(f"--controllers = {list(self.controllers)} names a controller twice")
        if self.trajectory not in TRACKING_TRAJECTORIES:
            raise MonteCarloError(f"--trajectory = {self.trajectory!r}; allowed: {', '.join(TRACKING_TRAJECTORIES)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise MonteCarloError(f"--seed = {self.seed!r} must be an integer >= 0")
        for name, strict in (("max_acceleration", True), ("size", True), ("load_stop_time", True),
                             ("noise_variance", False), ("load_mass", False), ("load_time", False)):
            value = getattr(self, name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            if not ok or (value <= 0 if strict else value < 0):
                raise MonteCarloError(f"{name.replace('_', '-')} = {value!r} must be a finite number "
                                      f"{'>' if strict else '>='} 0")
        if self.load_stop_time <= self.load_time:
            raise MonteCarloError(f"load_stop_time = {self.load_stop_time!r} s must be after load_time = "
                                  f"{self.load_time!r} s")
        for name, bounds in self.ranges.items():
            if name not in PARAMETER_RANGES:
                raise MonteCarloError(f"range of {name!r}: not a drawn plant parameter; allowed: "
                                      + ", ".join(PARAMETER_RANGES))
            low, high = bounds
            if not (math.isfinite(low) and math.isfinite(high) and low <= high):
                raise MonteCarloError(f"range of {name} = {bounds!r} must be finite with low <= high")
        folder = Path(self.fmu_dir)
        for file in self.fmu_files():
            if not (folder / file).is_file():
                raise MonteCarloError(f"{folder / file} not found: run `orthoglide build` (or `make fmus`) first")
        self._check_figure(folder / "TrajectoryGenerator.fmu")

    def _check_figure(self, trajectory_fmu: Path) -> None:
        """Refuse, before any run, a figure that the trajectory FMU would refuse in every sample: the
        same check (orthoglide_model.trajectories.check_feasible on the nominal robot, at the FMU's
        default force_limit [N] and sample time [s], as its modelDescription declares them)."""
        from orchestration.model_descriptions import model_description
        from orthoglide_model.parameters import RobotParameters
        from orthoglide_model.trajectories import check_feasible

        from ...simulation.scenarios import Scenario, reference_trajectory

        declared = {v.name: v for v in model_description(trajectory_fmu).modelVariables}
        for name in ("max_acceleration", "size"):
            low, high, value = float(declared[name].min), float(declared[name].max), getattr(self, name)
            if not low <= value <= high:
                raise MonteCarloError(f"--{name.replace('_', '-')} = {value!r} {declared[name].unit} is outside the "
                                      f"trajectory FMU's allowed range [{low:g}, {high:g}] {declared[name].unit}")
        start = {name: float(declared[name].start) for name in ("force_limit", "sample_time")}
        scenario = Scenario(trajectory=self.trajectory, max_acceleration=self.max_acceleration, size=self.size)
        try:
            check_feasible(reference_trajectory(scenario), RobotParameters(), start["force_limit"],
                           sample_time=start["sample_time"])
        except ValueError as err:
            raise MonteCarloError(f"the {self.trajectory} at --max-acceleration {self.max_acceleration:g} m/s² "
                                  f"and --size {self.size:g} m cannot run: {err}") from None

    def fmu_files(self) -> list[str]:
        """The FMU file names a campaign needs (trajectory, plant, chosen controllers)."""
        from ...simulation.scenarios import CONTROLLER_FMUS

        return (["TrajectoryGenerator.fmu", "OrthoglidePlant.fmu"]
                + [CONTROLLER_FMUS[c] for c in self.controllers if c in CONTROLLER_FMUS])

    def sample(self, index: int) -> Sample:
        """Sample ``index`` with its overrides applied."""
        drawn = draw_sample(self.seed, index, self.ranges)
        extra = self.overrides.get(index)
        if not extra:
            return drawn
        return Sample(index, {**drawn.parameters, **extra}, drawn.noise_seed)

    def identity(self) -> dict:
        """The settings that make two campaigns' samples comparable (not N, not the controllers)."""
        data = asdict(self)
        for name in ("samples", "controllers", "fmu_dir"):
            data.pop(name)
        data["ranges"] = {k: list(v) for k, v in self.ranges.items()}
        data["overrides"] = {str(k): dict(v) for k, v in sorted(self.overrides.items())}
        return data


def check_scheduler_address(address: str) -> str:
    """Return ``address`` if it reads ``tcp://host:port`` (or ``tls://``), else raise MonteCarloError."""
    match = _SCHEDULER.match(address.strip()) if isinstance(address, str) else None
    if match is None or not 1 <= int(match["port"]) <= 65535:
        raise MonteCarloError(f"--scheduler = {address!r} must read tcp://HOST:PORT or tls://HOST:PORT (port "
                              "1..65535), e.g. tcp://127.0.0.1:8786")
    return address.strip()


def parse_range(text: str) -> tuple[str, tuple[float, float]]:
    """``NAME=LOW:HIGH`` -> ``(NAME, (LOW, HIGH))`` for ``--range``, else raise MonteCarloError."""
    name, sep, bounds = str(text).partition("=")
    low, sep2, high = bounds.partition(":")
    name = name.strip()
    if not (sep and sep2) or name not in PARAMETER_RANGES:
        raise MonteCarloError(f"--range = {text!r} must read NAME=LOW:HIGH with NAME one of "
                              + ", ".join(PARAMETER_RANGES))
    try:
        values = float(low), float(high)
    except ValueError:
        raise MonteCarloError(f"--range = {text!r}: LOW and HIGH must be numbers") from None
    if not (math.isfinite(values[0]) and math.isfinite(values[1]) and values[0] <= values[1]):
        raise MonteCarloError(f"--range = {text!r}: LOW and HIGH must be finite with LOW <= HIGH")
    return name, values
