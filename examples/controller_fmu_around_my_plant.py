"""The controller FMU in FMPy around a plant of mine.

Any FMI host can drive a controller FMU. Here FMPy loads the native RGPC controller and a plain
Python loop closes it around *my* plant: the Orthoglide dynamics of orthoglide_model with a platform
30 % heavier and frictions 50 % higher than the controller's nominal model (any model with the
standard I/O would do: actuator positions and velocities in [m, m/s], forces out [N]). The
reference comes from the trajectory model, r(t + P) with the preview the controller expects.

    .venv/bin/python examples/controller_fmu_around_my_plant.py --out results/examples
"""

import argparse
import shutil
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from matplotlib.figure import Figure

from orthoglide_model import PlantSimulator, RobotParameters, igm
from orthoglide_model.trajectories import make_trajectory

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")
parser.add_argument("--out", default="results/examples", help="folder of the figure")
parser.add_argument("--stop-time", type=float, default=None, help="end of the run [s] (default: the figure + 0.1 s)")
args = parser.parse_args()

fmu = Path(args.fmus) / "native" / "RgpcController.fmu"
md = read_model_description(fmu)
vr = {v.name: v.valueReference for v in md.modelVariables}
te = 2.5e-3  # [s], the controller's sample_time
preview = 10  # [samples], its preview_steps: it wants r(t + 10 Te)

# my plant: heavier and with more friction than the controller's nominal model
mine = RobotParameters.nominal().with_errors({"platform_mass_error": 0.3, "viscous_friction_error": 0.5,
                                               "coulomb_friction_error": 0.5})
reference = make_trajectory("circle", 3.0, start_delay=0.05)
plant = PlantSimulator(mine, reference.start_point, position_noise_variance=1e-9, seed=1)
nominal = RobotParameters.nominal()

folder = extract(fmu)
controller = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                       instanceName="controller")
controller.instantiate()
controller.setupExperiment(startTime=0.0)
controller.enterInitializationMode()
controller.exitInitializationMode()

inputs = [vr[f"{name}_{i}"] for name in ("q_ref_preview", "q_meas", "qd_meas") for i in (1, 2, 3)]
outputs = [vr[f"force_{i}"] for i in (1, 2, 3)]
stop = args.stop_time if args.stop_time is not None else reference.end_time + 0.1
steps = round(stop / te)
errors = np.zeros((steps, 3))
time = np.arange(steps) * te
for k in range(steps):
    t = k * te
    r_ahead = igm(reference.position(t + preview * te), nominal)  # joint reference [m], P samples ahead
    controller.setReal(inputs, [*r_ahead, *plant.q_meas, *plant.qd_meas])
    force = controller.getReal(outputs)  # [N]: the law on these inputs (direct feedthrough)
    errors[k] = np.subtract(igm(reference.position(t), nominal), plant.q)
    controller.doStep(t, te)  # commits the sample
    plant.step(t, te, np.array(force))
controller.terminate()
controller.freeInstance()
shutil.rmtree(folder, ignore_errors=True)

norm = np.linalg.norm(errors, axis=1)
moving = (time >= reference.start_delay) & (time <= reference.end_time)
print(f"{steps} steps of {te * 1e3:g} ms; RMSE eq. 22 over the motion: {norm[moving].mean() / 3 * 1e3:.4f} mm, "
      f"peak error {norm.max() * 1e3:.4f} mm")

fig = Figure(figsize=(7, 3.5), layout="constrained")
ax = fig.subplots()
for i, axis in enumerate("xyz"):
    ax.plot(time, errors[:, i] * 1e3, lw=0.9, label=f"axis {axis}")
ax.set(xlabel="time [s]", ylabel="joint tracking error [mm]", title="RGPC FMU around my plant")
ax.grid(True, alpha=0.3)
ax.legend()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)
fig.savefig(out / "controller_fmu_around_my_plant.png", dpi=110)
print(f"figure: {out / 'controller_fmu_around_my_plant.png'}")
