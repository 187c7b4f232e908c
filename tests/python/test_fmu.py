"""The FMU checked by a client nobody here wrote: FMPy validates it and simulates it, and its
runs equal `hydropos simulate` of the scenarios with the same input changes (issue 24)."""
import json

import numpy as np
import pytest
from fmpy import read_model_description, extract
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.simulation import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import ROOT, hydropos


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    path = tmp_path_factory.mktemp("fmu") / "cylinder.fmu"
    hydropos("fmu", "--out", path)
    return path


def simulate_csv(tmp_path, scenario, *extra):
    out = tmp_path / (scenario.replace("/", "_") + ".csv")
    hydropos("simulate", "--scenario", scenario, "--sample-dt", "1e-3", "--csv", out, *extra)
    return np.genfromtxt(out, delimiter=",", names=True)


def unzipped(fmu, tmp_path):
    """The FMU extracted under the test's own folder: FMPy's default, a fresh folder in the
    system's temp that nothing removes, left 23 MB behind each run."""
    return extract(str(fmu), unzipdir=tmp_path / "unzipped")


def inputs(rows):
    """FMPy's input signals: (t, valve_1, valve_2, sleeve_deg, damper) rows; a change at a
    communication point is two rows at its time (before, after)."""
    dtype = [("time", np.float64), ("valve_1", np.bool_), ("valve_2", np.bool_),
             ("sleeve_deg", np.float64), ("damper", np.bool_)]
    # FMPy interpolates between rows: the last row holds the inputs to the end
    return np.array(rows + [(1e3, *rows[-1][1:])], dtype=dtype)


def run(fmu, rows, stop, **start):
    return simulate_fmu(
        str(fmu), stop_time=stop, output_interval=1e-3, input=inputs(rows),
        start_values={"start_position": 3, **start},
        output=["z", "v_z", "p1", "p2", "p_l1", "p_l2", "Q_l1", "Q_l2", "y", "v_y", "p_a", "friction"],
    )


def assert_matches(res, csv):
    assert len(res) == len(csv)
    np.testing.assert_allclose(res["time"], csv["t"], atol=1e-12)
    # the tolerances: 2e-3 mm in z, 0.01 MPa in p1, p2
    assert np.max(np.abs(res["z"] - csv["z"])) * 1e3 <= 2e-3
    for p in ("p1", "p2"):
        assert np.max(np.abs(res[p] - csv[p])) / 1e6 <= 0.01, p


def test_fmpy_validates_the_fmu(fmu):
    assert validate_fmu(str(fmu)) == []


def test_the_paper_move_without_the_damper(fmu, tmp_path):
    csv = simulate_csv(tmp_path, "assets/scenarios/paper_no_damper.toml")
    res = run(fmu, [(0.0, True, False, 0.0, False)], 0.3)
    assert_matches(res, csv)
    # the same run, not only a close one: the FMU drives simulate's solver steps
    assert np.max(np.abs(res["z"] - csv["z"])) < 1e-9


def test_the_paper_move_with_the_damper(fmu, tmp_path):
    csv = simulate_csv(tmp_path, "assets/scenarios/paper_damper.toml")
    res = run(fmu, [(0.0, True, False, 0.0, True)], 0.3)
    assert_matches(res, csv)
    assert np.max(np.abs(res["y"] - csv["y"])) < 1e-9


def test_a_sleeve_turn_and_a_valve_reversal_at_communication_points(fmu, tmp_path):
    csv = simulate_csv(tmp_path, "tests/data/fmu_events.toml")
    res = run(fmu, [
        (0.0, True, False, 0.0, False),
        (0.15, True, False, 0.0, False), (0.15, True, False, 90.0, False),
        (0.25, True, False, 90.0, False), (0.25, False, True, 90.0, False),
    ], 0.4)
    assert_matches(res, csv)
    # it did travel: to target 1, then 2, then 4 (within the move's deviation)
    md = read_model_description(str(fmu))
    start = {v.name: float(v.start) for v in md.modelVariables if v.name.startswith("positions.")}
    z = dict(zip(np.round(res["time"], 6), res["z"]))
    assert abs(z[0.149] - start["positions.1"]) < 3e-3
    assert abs(z[0.249] - start["positions.2"]) < 3e-3
    assert abs(z[0.4] - start["positions.4"]) < 3e-3


def test_a_refused_parameter_is_an_fmi_error_with_the_cli_message(fmu, tmp_path):
    cli = hydropos("simulate", "--scenario", "assets/scenarios/paper_no_damper.toml",
                   "--set", "F_c=-5", check=False)
    assert cli.returncode != 0
    # the CLI says "--set F_c=-5: <message>"; the FMU logs the message
    message = cli.stderr.split("--set F_c=-5: ", 1)[1].strip()
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    logged = []

    def logger(env, status, category, text):
        logged.append((status, category.decode(), text.decode()))

    slave = FMU3Slave(guid=md.guid, unzipDirectory=unzipped(fmu, tmp_path),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="refused")
    slave.instantiate(logMessage=logger)
    slave.setFloat64([vr["F_c"]], [-5.0])
    slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        slave.exitInitializationMode()
    assert (3, "logStatusError", message) in logged, logged
    slave.freeInstance()


def test_a_start_position_out_of_range_is_refused(fmu, tmp_path):
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    logged = []
    slave = FMU3Slave(guid=md.guid, unzipDirectory=unzipped(fmu, tmp_path),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="start")
    slave.instantiate(logMessage=lambda env, s, c, m: logged.append(m.decode()))
    slave.setInt32([vr["start_position"]], [5])
    slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        slave.exitInitializationMode()
    assert any("`start_position` = 5 is not a target: it must be 1, 2, 3 or 4" in m for m in logged)
    slave.freeInstance()


def test_the_fmus_start_values_are_the_parameter_set_it_was_written_with(tmp_path):
    path = tmp_path / "light.fmu"
    hydropos("fmu", "--out", path, "--set", "F_c=50", "--set", "m=2.5")
    md = read_model_description(str(path))
    start = {v.name: v.start for v in md.modelVariables}
    assert float(start["F_c"]) == 50 and float(start["m"]) == 2.5
    csv = simulate_csv(tmp_path, "assets/scenarios/paper_no_damper.toml",
                       "--set", "F_c=50", "--set", "m=2.5")
    res = run(path, [(0.0, True, False, 0.0, False)], 0.3)
    assert_matches(res, csv)
    assert np.max(np.abs(res["z"] - csv["z"])) < 1e-9
