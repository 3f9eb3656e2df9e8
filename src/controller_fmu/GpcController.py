"""GpcController FMU: Generalized predictive control (GPC): nominal inverse-dynamics inner loop + GPC of the CARIMA double integrator in RST form (paper eq. 6-8).

Standard controller I/O (identical in every controller FMU): inputs q_ref_preview_1..3 [m],
q_meas_1..3 [m], qd_meas_1..3 [m/s]; outputs force_1..3 [N]. See fmu_support.controller_slave.
"""

from fmu_support.controller_slave import ControllerSlave
from fmu_support.workarounds import hold_script_namespace

hold_script_namespace(globals())  # runs at every instantiation: see fmu_support.workarounds


class GpcController(ControllerSlave):
    CONTROLLER = "gpc"
    DESCRIPTION = "Generalized predictive control (GPC): nominal inverse-dynamics inner loop + GPC of the CARIMA double integrator in RST form (paper eq. 6-8). Te = 2.5 ms; SI units."
