"""CtcController FMU: Computed-torque control (CTC): nominal inverse-dynamics inner loop + Tustin PID with derivative filter in RST form (paper eq. 3-5).

Standard controller I/O (identical in every controller FMU): inputs q_ref_preview_1..3 [m],
q_meas_1..3 [m], qd_meas_1..3 [m/s]; outputs force_1..3 [N]. See fmu_support.controller_slave.
"""

from fmu_support.controller_slave import ControllerSlave
from fmu_support.workarounds import hold_script_namespace

hold_script_namespace(globals())  # runs at every instantiation: see fmu_support.workarounds


class CtcController(ControllerSlave):
    CONTROLLER = "ctc"
    DESCRIPTION = "Computed-torque control (CTC): nominal inverse-dynamics inner loop + Tustin PID with derivative filter in RST form (paper eq. 3-5). Te = 2.5 ms; SI units."
