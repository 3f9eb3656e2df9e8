"""Bad input at every entry point: one table of cases, each with the message it must give.

Entry points: command-line options, FMU parameters (through the CLI's --param and directly), scenario
and system JSON files, CSVs given to compare, output folders. A usage error exits with code 2 and a
one-line message naming the value (no traceback).
"""

import json

import pandas as pd
import pytest

from orthoglide.cli import main
from orthoglide_control.designs import design


@pytest.fixture(scope="module")
def files(fmu_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    good = design("ctc").to_dict()
    (d / "unstable.json").write_text(json.dumps(dict(good, R=[-x for x in good["R"]], T=[-x for x in good["T"]])))
    (d / "misshaped.json").write_text(json.dumps(dict(good, R=[])))
    (d / "not_an_fmu.fmu").write_text("plain text")
    (d / "scenario_bad_key.json").write_text(json.dumps({"acceleration": 3}))
    (d / "scenario_bad_type.json").write_text(json.dumps({"max_acceleration": "fast"}))
    (d / "scenario_not_json.json").write_text("{controller: ctc")
    (d / "a_file").write_text("")
    system = {"components": [{"name": "plant", "path": str(fmu_dir / "OrthoglidePlant.fmu")},
                             {"name": "controller", "path": str(fmu_dir / "CtcController.fmu")}],
              "connections": ["plant.qd_meas_1 -> controller.q_meas_1"]}
    (d / "system_units.json").write_text(json.dumps(system))
    (d / "system_broken.json").write_text(json.dumps({"components": []}))
    plant = {"name": "plant", "path": str(fmu_dir / "OrthoglidePlant.fmu")}
    trajectory = {"name": "trajectory", "path": str(fmu_dir / "TrajectoryGenerator.fmu")}
    for name, component in {"seed_text": dict(plant, parameters={"seed": "abc"}),
                            "seed_big": dict(plant, parameters={"seed": 2 ** 40}),
                            "gravity_bool": dict(plant, parameters={"gravity": True}),
                            "shape_number": dict(trajectory, parameters={"shape": 3}),
                            "missing_fmu": dict(plant, path=str(d / "nowhere.fmu")),
                            "name_number": dict(plant, name=3),
                            "parameters_list": dict(plant, parameters=[1])}.items():
        (d / f"system_{name}.json").write_text(json.dumps({"components": [component], "connections": []}))
    (d / "system_connection_number.json").write_text(json.dumps({"components": [plant], "connections": [3]}))
    (d / "system_list.json").write_text(json.dumps([plant]))
    (d / "scenario_param_text.json").write_text(json.dumps({"params": {"plant.seed": "abc"}}))
    (d / "scenario_param_list.json").write_text(json.dumps({"params": {"plant.gravity": [9.81]}}))
    (d / "scenario_param_no_component.json").write_text(json.dumps({"params": {"gravity": 9.81}}))
    assert main(["run", "--stop-time", "0.05", "--fmus", str(fmu_dir), "--out", str(d / "ref.csv")]) == 0
    df = pd.read_csv(d / "ref.csv")
    df.drop(columns=["plant.q_1"]).to_csv(d / "missing_column.csv", index=False)
    df.assign(**{"plant.q_2": "x"}).to_csv(d / "malformed_column.csv", index=False)
    return d


RUN = ["run", "--stop-time", "0.05"]

# (id, command line with {d} = the files folder, expected exit code, expected message)
CASES = [
    ("sample time zero", RUN + ["--param", "controller.sample_time=0"], 2,
     "sample_time = 0.0 s is outside the allowed range [1e-05, 1.0] s"),
    ("sample time NaN", RUN + ["--param", "controller.sample_time=nan"], 2,
     "sample_time = nan s must be a finite number"),
    ("trajectory sample time negative", RUN + ["--param", "trajectory.sample_time=-0.001"], 2,
     "sample_time = -0.001 s is outside the allowed range"),
    ("step size differs from the sample time",
     ["simulate", "{d}/system_step.json", "--stop-time", "0.01", "--step-size", "0.001", "--out", "{d}/o.csv"], 2,
     "communication step 0.001 s differs from sample_time = 0.0025 s"),
    ("negative mass", RUN + ["--param", "plant.platform_mass=-1"], 2,
     "platform_mass = -1.0 kg is outside the allowed range [0.0, 100.0] kg"),
    ("negative mass of the nominal model", RUN + ["--param", "controller.leg_mass=-0.5"], 2,
     "leg_mass = -0.5 kg is outside the allowed range"),
    ("negative noise variance", ["run", "--noise-variance=-1e-9"], 2, "--noise-variance = '-1e-9' must be a finite number >= 0 [m²]"),
    ("negative variance as FMU parameter", RUN + ["--param", "plant.velocity_noise_variance=-1"], 2,
     "velocity_noise_variance = -1.0 m2/s2 is outside the allowed range"),
    ("unknown controller", RUN + ["--controller", "pid"], 2,
     "controller = 'pid' is neither one of ctc, gpc, rgpc nor an existing FMU file"),
    ("unknown trajectory", ["run", "--trajectory", "square"], 2, "invalid choice: 'square'"),
    ("unknown trajectory in a scenario file", ["run", "--scenario", "{d}/scenario_traj.json"], 2,
     "scenario key 'trajectory' = 'spiral'; allowed: triangle, circle, hold"),
    ("a path that is not an FMU", RUN + ["--controller", "{d}/not_an_fmu.fmu"], 2, "is not a valid FMU"),
    ("an FMU without the standard I/O", RUN + ["--controller", "{fmus}/TrajectoryGenerator.fmu"], 2,
     "lacks the standard controller I/O: missing inputs ['q_ref_preview_1'"),
    ("mismatched units in a connection",
     ["simulate", "{d}/system_units.json", "--stop-time", "0.01", "--out", "{d}/o.csv"], 2,
     "unit 'm/s' -> 'm' do not agree"),
    ("malformed system file", ["simulate", "{d}/system_broken.json", "--stop-time", "0.01", "--out", "{d}/o.csv"],
     2, "system description lacks 'connections'"),
    ("trajectory outside the workspace", RUN + ["--size", "0.19"], 2, "outside the workspace cube"),
    ("acceleration beyond the force limit", RUN + ["--max-acceleration", "90"], 2,
     "beyond force_limit = 400 N"),
    ("an unstable RST set", RUN + ["--controller", "ctc", "--param", "controller.rst_file={d}/unstable.json"], 2,
     "is unstable (largest pole |z| = "),
    ("a mis-shaped RST set", RUN + ["--controller", "ctc", "--param", "controller.rst_file={d}/misshaped.json"],
     2, "R must have at least one coefficient"),
    ("preview too short for the design", RUN + ["--param", "controller.preview_steps=3"], 2,
     "preview_steps = 3 is too small for this design"),
    ("unknown scenario key", ["run", "--scenario", "{d}/scenario_bad_key.json", "--out", "{d}/o.csv"], 2,
     "unknown key(s) ['acceleration']"),
    ("wrong type in a scenario file", ["run", "--scenario", "{d}/scenario_bad_type.json", "--out", "{d}/o.csv"],
     2, "scenario key 'max_acceleration' = 'fast' must be a finite number"),
    ("scenario file not JSON", ["run", "--scenario", "{d}/scenario_not_json.json", "--out", "{d}/o.csv"], 2,
     "is not valid JSON"),
    ("missing column in a CSV to compare", ["compare", "{d}/missing_column.csv", "{d}/ref.csv"], 2,
     "lacks column(s) ['plant.q_1']"),
    ("malformed column in a CSV to compare", ["compare", "{d}/malformed_column.csv", "{d}/ref.csv"], 2,
     "non-numeric column(s) ['plant.q_2']"),
    ("CSV to compare missing", ["compare", "{d}/nowhere.csv", "{d}/ref.csv"], 2, "nowhere.csv: no such file"),
    ("output folder not writable (run)", RUN + ["--out", "{d}/a_file/result.csv"], 2,
     "a_file is not writable: a file is in the way"),
    ("output folder not writable (campaign)", ["campaign", "paper", "--out", "{d}/a_file/paper"], 2,
     "is not writable: a file is in the way"),
    ("campaign jobs zero", ["campaign", "paper", "--jobs", "0", "--out", "{d}/c0"], 2, "--jobs = 0 must be an integer >= 1"),
    ("Monte Carlo figure beyond the trajectory FMU's range", ["campaign", "montecarlo", "--samples", "2",
     "--max-acceleration", "1e9", "--out", "{d}/mc1"], 2,
     "--max-acceleration = 1000000000.0 m/s2 is outside the trajectory FMU's allowed range [0.001, 100] m/s2"),
    ("Monte Carlo figure beyond the force limit", ["campaign", "montecarlo", "--samples", "2",
     "--max-acceleration", "90", "--out", "{d}/mc2"], 2,
     "needs an actuator force of 1211 N (axis 1, t = 0.119961 s), beyond force_limit = 400 N"),
    ("campaign without built FMUs", ["campaign", "paper", "--quick", "--fmus", "{d}/nofmus", "--out", "{d}/c1"], 2,
     "OrthoglidePlant.fmu, CtcController.fmu, GpcController.fmu, RgpcController.fmu not found in"),
    # --param values are converted to the FMI type the FMU declares, before any FMU is instantiated
    ("--param text for an Integer", RUN + ["--param", "plant.seed=abc"], 2,
     "parameter plant.seed = 'abc' does not fit its FMI type Integer: expected an integer in "
     "[-2147483648, 2147483647]"),
    ("--param fraction for an Integer", RUN + ["--param", "plant.seed=1.5"], 2,
     "parameter plant.seed = '1.5' does not fit its FMI type Integer"),
    ("--param beyond the 32-bit Integer", RUN + ["--param", "plant.seed=99999999999"], 2,
     "parameter plant.seed = '99999999999' does not fit its FMI type Integer"),
    ("--param Boolean text for a Real", RUN + ["--param", "plant.gravity=true"], 2,
     "parameter plant.gravity = 'true' does not fit its FMI type Real: expected a number"),
    ("--param text for a Real", RUN + ["--param", "controller.force_limit=lots"], 2,
     "parameter controller.force_limit = 'lots' does not fit its FMI type Real"),
    ("--param mismatch for export-ssp", ["export-ssp", "--out", "{d}/x.ssp", "--fmus", "{fmus}", "--param",
                                          "plant.seed=abc"], 2,
     "parameter plant.seed = 'abc' does not fit its FMI type Integer"),
    ("scenario-file parameter of the wrong type", ["run", "--scenario", "{d}/scenario_param_text.json",
                                                    "--stop-time", "0.05"], 2,
     "parameter plant.seed = 'abc' does not fit its FMI type Integer"),
    ("scenario-file parameter that is a list", ["run", "--scenario", "{d}/scenario_param_list.json",
                                                 "--stop-time", "0.05"], 2,
     "parameter plant.gravity = [9.81] does not fit its FMI type Real"),
    ("scenario-file parameter without its component", ["run", "--scenario", "{d}/scenario_param_no_component.json",
                                                        "--stop-time", "0.05"], 2,
     "parameter 'gravity' must read 'COMPONENT.NAME'"),
    ("system parameter text for an Integer", ["simulate", "{d}/system_seed_text.json", "--stop-time", "0.01",
                                              "--out", "{d}/o.csv"], 2,
     "parameter plant.seed = 'abc' does not fit its FMI type Integer"),
    ("system parameter beyond the 32-bit Integer", ["simulate", "{d}/system_seed_big.json", "--stop-time", "0.01",
                                                    "--out", "{d}/o.csv"], 2,
     "parameter plant.seed = 1099511627776 does not fit its FMI type Integer"),
    ("system parameter Boolean for a Real", ["simulate", "{d}/system_gravity_bool.json", "--stop-time", "0.01",
                                             "--out", "{d}/o.csv"], 2,
     "parameter plant.gravity = True does not fit its FMI type Real"),
    ("system parameter number for a String", ["simulate", "{d}/system_shape_number.json", "--stop-time", "0.01",
                                              "--out", "{d}/o.csv"], 2,
     "parameter trajectory.shape = 3 does not fit its FMI type String: expected a string"),
    # other values that used to end in a traceback or in an unclear message
    ("system component FMU missing", ["simulate", "{d}/system_missing_fmu.json", "--stop-time", "0.01",
                                      "--out", "{d}/o.csv"], 2, "plant: load failed: "),
    ("system component name not a string", ["simulate", "{d}/system_name_number.json", "--stop-time", "0.01",
                                            "--out", "{d}/o.csv"], 2,
     "system description: components[0]: 'name' = 3 must be a string"),
    ("system parameters not an object", ["simulate", "{d}/system_parameters_list.json", "--stop-time", "0.01",
                                         "--out", "{d}/o.csv"], 2,
     "components[0]: 'parameters' must be an object mapping names to values"),
    ("system connection not a string", ["simulate", "{d}/system_connection_number.json", "--stop-time", "0.01",
                                        "--out", "{d}/o.csv"], 2,
     "connections[0] = 3 must be a string 'a.x -> b.y'"),
    ("system description not an object", ["simulate", "{d}/system_list.json", "--stop-time", "0.01",
                                          "--out", "{d}/o.csv"], 2, "system description must be a JSON object, found list"),
    ("design sample period beyond float range", ["design", "ctc", "--Te", "1e300"], 2,
     "--Te = '1e300' must be a finite number >= 1e-05 and <= 1 [s]"),
    ("design pulsation beyond float range", ["design", "ctc", "--omega-r", "1e300"], 2,
     "give PID gains beyond the float range"),
    ("design horizon longer than any preview", ["design", "gpc", "--N2", "100000"], 2,
     "--N2 = 100000 must be an integer >= 1 and <= 100"),
    ("design Youla numerator degree beyond the controllers' polynomials", ["design", "rgpc", "--deg-N", "10000"], 2,
     "--deg-N = 10000 must be an integer >= 0 and <= 100"),
    ("design Youla denominator degree beyond the controllers' polynomials", ["design", "rgpc", "--deg-D", "25"], 2,
     "--deg-D = 25 must be an integer >= 0 and <= 24"),
    ("design horizons out of order", ["design", "gpc", "--N1", "5", "--N2", "2"], 2, "N2 must be >= N1 = 5, got 2"),
    ("build of an unknown FMU", ["build", "--only", "Nosuch", "--out", "{d}/b"], 2,
     "--only: unknown FMU(s) ['Nosuch']; available: OrthoglidePlant"),
    ("negative tube width for compare", ["compare", "{d}/ref.csv", "{d}/ref.csv", "--tube-dx", "-1"], 2,
     "--tube-dx = -1 must be an integer >= 0"),
]


@pytest.fixture(scope="module")
def prepared(files, fmu_dir):
    (files / "scenario_traj.json").write_text(json.dumps({"trajectory": "spiral"}))
    system = {"components": [{"name": "controller", "path": str(fmu_dir / "CtcController.fmu")}],
              "connections": []}
    (files / "system_step.json").write_text(json.dumps(system))
    return files


@pytest.mark.parametrize("argv, code, message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_rejected_with_a_clear_message(prepared, fmu_dir, capsys, argv, code, message):
    argv = [a.format(d=prepared, fmus=fmu_dir) for a in argv]
    if argv[0] in ("run", "campaign") and "--fmus" not in argv:
        argv += ["--fmus", str(fmu_dir)]
    if argv[0] == "run" and "--out" not in argv:
        argv += ["--out", str(prepared / "o.csv")]
    try:
        result = main(argv)
    except SystemExit as exit_info:  # argparse's own usage errors
        result = exit_info.code
    err = capsys.readouterr().err
    assert result == code, err
    assert message in err
    assert "Traceback" not in err
