"""RgpcController FMU: Robustified GPC (RGPC): nominal inverse-dynamics inner loop + GPC robustified by a Youla parameter Q1 = N/D from a convex optimisation (paper eq. 9-14, 21).

Standard controller I/O (identical in every controller FMU): inputs q_ref_preview_1..3 [m],
q_meas_1..3 [m], qd_meas_1..3 [m/s]; outputs force_1..3 [N]. See fmu_support.controller_slave.
"""

from fmu_support.controller_slave import ControllerSlave
from fmu_support.workarounds import hold_script_namespace

hold_script_namespace(globals())  # runs at every instantiation: see fmu_support.workarounds


class RgpcController(ControllerSlave):
    CONTROLLER = "rgpc"
    DESCRIPTION = "Robustified GPC (RGPC): nominal inverse-dynamics inner loop + GPC robustified by a Youla parameter Q1 = N/D from a convex optimisation (paper eq. 9-14, 21). Te = 2.5 ms; SI units."
