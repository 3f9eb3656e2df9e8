"""The trivial pass-through FMUs of bench/run.py (native/passthrough): the twin's interface, built
with the same FMI layer, outputs = inputs (output j = input j mod n)."""

from fmpy import read_model_description
from fmpy.validation import validate_fmu

from native_fmus.build import build_native_fmu, native_source_hash
from native_fmus.models import NativeModel
from orchestration import FmuComponent


def test_passthrough_controller_has_the_twins_interface_and_passes_inputs(fmu_dir, tmp_path):
    twin = fmu_dir / "CtcController.fmu"
    fmu = build_native_fmu(NativeModel("CtcController", "passthrough"), twin, tmp_path, native_source_hash(),
                           win64=False)
    assert validate_fmu(str(fmu)) == []
    names = [v.name for v in read_model_description(str(fmu)).modelVariables]
    assert names == [v.name for v in read_model_description(str(twin)).modelVariables]
    with FmuComponent("controller", fmu) as ctrl:
        ctrl.instantiate()
        ctrl.initialize(0.0)
        inputs = [f"{p}_{i}" for p in ("q_ref_preview", "q_meas", "qd_meas") for i in (1, 2, 3)]
        ctrl.set_real(ctrl.value_references(inputs), [float(k) for k in range(9)])
        assert ctrl.get_real(ctrl.value_references(["force_1", "force_2", "force_3"])) == [0.0, 1.0, 2.0]
        ctrl.do_step(0.0, 2.5e-3)
