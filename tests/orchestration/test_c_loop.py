"""The master's loop in C (orchestration.c_loop) against its Python loop: the same rows to the bit,
the same error at the same step with the same partial rows (FMI 2.0 and 3.0), progress, and the C
code itself under the sanitizers."""

from __future__ import annotations

import numpy as np
import pytest

from orchestration import FmuError, Master
from orchestration.c_loop import c_loop_library
from orthoglide.simulation.scenarios import Scenario, build_system

TE = 2.5e-3


def _both(scenario, **kwargs):
    spec, stop = build_system(scenario)
    return [Master(spec, TE, exchange=scenario.exchange, loop=loop, **kwargs).run(stop) for loop in ("python", "c")]


def test_the_library_builds_here():
    library, reason = c_loop_library()
    assert library is not None, reason


@pytest.mark.parametrize("exchange", ["ordered", "jacobi"])
def test_c_loop_equals_python_loop_to_the_bit(flavour_dir, exchange):
    scenario = Scenario(controller="rgpc", trajectory="circle", max_acceleration=3.0, stop_time=0.4,
                        noise_variance=1e-9, seed=3, exchange=exchange, fmu_dir=str(flavour_dir))
    python, c = _both(scenario)
    assert python.ok and c.ok, (python.error, c.error)
    assert (python.loop, c.loop) == ("python", "c")
    assert python.columns == c.columns and python.data.shape == c.data.shape == (161, len(c.columns))
    assert np.array_equal(python.data, c.data)
    assert np.ptp(c.column("plant.q_meas_1")) > 1e-3  # the robot moved


@pytest.mark.parametrize("folder, do_step", [("native_fmu_dir", "fmi2DoStep"), ("native_fmi3_fmu_dir", "fmi3DoStep")])
def test_a_failure_is_the_same_error_at_the_same_step_with_the_same_rows(request, folder, do_step):
    falling = Scenario(controller="gpc", trajectory="hold", stop_time=1.0, params={"controller.force_limit": 1e-3},
                       fmu_dir=str(request.getfixturevalue(folder)))
    python, c = _both(falling)
    for result in (python, c):
        assert isinstance(result.error, FmuError)
        assert result.error.component == "plant" and result.error.call == do_step
    assert str(python.error) == str(c.error)  # component, call, time and the FMU's log
    assert (python.loop, c.loop) == ("python", "c")
    assert 10 < len(c.data) < 400 and np.array_equal(python.data, c.data)


def test_progress_is_reported_in_order_up_to_the_last_step(native_fmu_dir):
    spec, stop = build_system(Scenario(controller="ctc", trajectory="hold", stop_time=0.5,
                                       fmu_dir=str(native_fmu_dir)))
    seen = []
    result = Master(spec, TE, loop="c").run(stop, progress=lambda k, n: seen.append((k, n)))
    assert result.ok
    steps = round(stop / TE)
    assert seen[-1] == (steps, steps) and len(seen) >= 50
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:])) and all(n == steps for _, n in seen)


def test_an_unknown_loop_is_named():
    with pytest.raises(ValueError, match="loop = 'fast'; allowed: auto, c, python"):
        Master(None, TE, loop="fast")


def test_the_c_loop_is_clean_under_the_sanitizers(tmp_path):
    """plan_loop.c driven by tests/orchestration/plan_loop_driver.c (two toy instances, two chunks,
    then a failing step), built with -fsanitize=address,undefined: rows and failure report checked in C."""
    import shutil
    import subprocess
    from pathlib import Path

    from orchestration.c_loop import SOURCE

    cc = shutil.which("cc") or shutil.which("gcc")
    assert cc, "no C compiler (scripts/install-system-deps.sh installs gcc)"
    driver, program = Path(__file__).with_name("plan_loop_driver.c"), tmp_path / "plan_loop_driver"
    subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fsanitize=address,undefined",
                    "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g", f"-I{SOURCE.parent}", "-o",
                    str(program), str(driver)], check=True, capture_output=True, text=True)
    done = subprocess.run([str(program)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stdout + done.stderr


@pytest.fixture
def python_sigint_handler():
    """Python's own SIGINT handler for the test: a test run started in the background by a shell
    without job control inherits SIGINT ignored, and the master rightly keeps a handler it did not
    install (orchestration.interrupts)."""
    import signal

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.mark.parametrize("loop", ["c", "python"])
def test_ctrl_c_stops_either_loop_with_a_keyboard_interrupt(flavour_dir, loop, python_sigint_handler):
    """SIGINT during a run ends it with KeyboardInterrupt and the rows so far, whatever code the
    signal lands in (a pythonfmu FMU's own Python code turned it into an FMI error before)."""
    import os
    import signal

    spec, stop = build_system(Scenario(controller="gpc", trajectory="hold", stop_time=20.0, fmu_dir=str(flavour_dir)))
    sent = []

    def progress(k, n):
        if not sent and k >= n // 20:
            sent.append(k)
            os.kill(os.getpid(), signal.SIGINT)

    result = Master(spec, TE, loop=loop).run(stop, progress=progress)
    assert isinstance(result.error, KeyboardInterrupt), result.error
    assert sent and sent[0] < len(result.data) < round(stop / TE) + 1
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # put back
