"""The closed loop of a scenario on the plain Python objects, without FMI.

The same trajectory, controller law and plant as the FMUs of :func:`~orthoglide.simulation.scenarios.build_system`,
stepped in one Python loop: the reference for "the master adds no delay" (tests) and for the cost
of the FMI layer (benchmark). ``delay = 1`` reproduces a Jacobi exchange.
"""

from __future__ import annotations

import numpy as np

from orthoglide_control.computed_torque import ComputedTorqueController
from orthoglide_control.builtin import builtin_design
from orthoglide_model import PlantSimulator, RobotParameters, igm

from .scenarios import PAPER_UNCERTAINTY, SAMPLE_TIME, Scenario, reference_trajectory

__all__ = ["true_parameters", "direct_loop"]


def true_parameters(scenario: Scenario, nominal: RobotParameters) -> RobotParameters:
    """The plant's parameters of ``scenario`` (the paper-style errors, if enabled)."""
    return nominal.with_errors(PAPER_UNCERTAINTY) if scenario.uncertainty else nominal


def direct_loop(scenario: Scenario, stop: float, delay: int = 0, rst=None) -> tuple[np.ndarray, np.ndarray]:
    """Simulate ``scenario`` up to ``stop`` [s]; returns q [m] and the applied forces [N] per sample.

    With ``delay = 1`` the plant receives the controller's previous output, as in a Jacobi host,
    except at t0, where the values are exchanged in dependency order (as those hosts do through the
    initialisation). ``rst``: the outer-loop design (default: the built-in design of the scenario's
    controller for ``delay``).
    """
    nominal = RobotParameters.nominal()
    traj = reference_trajectory(scenario)
    plant = PlantSimulator(true_parameters(scenario, nominal), traj.start_point,
                           position_noise_variance=scenario.noise_variance, seed=scenario.seed)
    preview = scenario.preview_steps
    rst = rst if rst is not None else builtin_design(scenario.controller, loop_delay_steps=delay)
    ctrl = ComputedTorqueController(rst, nominal, preview)
    steps = round(stop / SAMPLE_TIME)
    previous = None
    qs, forces = [], []
    for k in range(steps + 1):
        r = igm(traj.position((k + preview) * SAMPLE_TIME), nominal)
        force = ctrl.forces(plant.q_meas, plant.qd_meas, r)
        applied = previous if delay and previous is not None else force
        qs.append(plant.q)
        forces.append(applied)
        if k == steps:
            break
        ctrl.commit(plant.q_meas, r)
        plant.step(k * SAMPLE_TIME, SAMPLE_TIME, applied)
        previous = force
    return np.array(qs), np.array(forces)
