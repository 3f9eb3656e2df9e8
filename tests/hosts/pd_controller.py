"""Source of a foreign controller FMU for the tests: a PD law with gravity feed-forward, written
against pythonfmu only (none of our packages), with the standard controller I/O."""

PD_SCRIPT = '''
import ctypes

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

# pythonfmu 0.7.0's loader drops one reference to this module's namespace per instantiation
ctypes.pythonapi.Py_IncRef(ctypes.py_object(globals()))


class PdTestController(Fmi2Slave):
    author = "tests/hosts"
    description = "PD position control with gravity feed-forward (standard controller I/O)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.kp = 3.0e4          # [N/m]
        self.kd = 1.2e3          # [N.s/m]
        self.gravity_force = 72.594  # [N] on the y actuator (axis 2) at rest: g·7.4 kg
        for i in (1, 2, 3):
            for name, start in ((f"q_ref_preview_{i}", 0.31058), (f"q_meas_{i}", 0.31058), (f"qd_meas_{i}", 0.0)):
                setattr(self, name, start)
                self.register_variable(Real(name, causality=Fmi2Causality.input))
            self.register_variable(Real(f"force_{i}", causality=Fmi2Causality.output,
                                        getter=(lambda i=i: self._force(i))))
        for name in ("kp", "kd", "gravity_force"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))

    def _force(self, i):
        try:
            e = getattr(self, f"q_ref_preview_{i}") - getattr(self, f"q_meas_{i}")
            ff = self.gravity_force if i == 2 else 0.0
            return ff + self.kp * e - self.kd * getattr(self, f"qd_meas_{i}")
        except Exception:
            return float("nan")

    def do_step(self, current_time, step_size):
        return True
'''


def build_pd_fmu(folder):
    """Build PdTestController.fmu in ``folder`` with pythonfmu's FmuBuilder; return its path."""
    from pathlib import Path

    from pythonfmu import FmuBuilder

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    script = folder / "PdTestController.py"
    script.write_text(PD_SCRIPT)
    return Path(FmuBuilder.build_FMU(script, dest=folder))
