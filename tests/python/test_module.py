"""The Python module `hydropos` (issue 24): each function gives what its command prints or
writes — the trajectory equals `simulate --csv` to its last printed digit, the events and
moves equal `--json`, a sweep equals `sweep --csv`, the modes equal `modes --json` — and an
error is an exception with the command line's message. Run by tests/python_module.rs, which
builds the module once with `pip install .`."""
import csv
import json
import threading

import pandas as pd
import pytest

import hydropos
from conftest import hydropos as cli

SCENARIO = "assets/scenarios/paper_no_damper.toml"


def rust_e12(v):
    """A number as the CSV prints it (Rust's `{:.12e}`: no `+`, no leading zeros in the
    exponent)."""
    mantissa, exp = f"{v:.12e}".split("e")
    return f"{mantissa}e{int(exp)}"


def rust_t(t):
    """A time as the CSV prints it (ten decimals, trailing zeros cut)."""
    s = f"{t:.10f}".rstrip("0").rstrip(".")
    return s or "0"


@pytest.fixture(scope="module")
def run(root):
    return hydropos.simulate(scenario=str(root / SCENARIO), sample_dt=1e-4)


def test_the_trajectory_equals_the_cli_csv_to_the_last_printed_digit(run, root, tmp_path):
    out = tmp_path / "run.csv"
    cli("simulate", "--scenario", SCENARIO, "--csv", out)
    with open(out) as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    df = run.trajectory
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == header
    assert len(df) == len(rows) == 3001
    for k, row in enumerate(rows):
        printed = [rust_t(df["t"].iat[k])] + [rust_e12(df[c].iat[k]) for c in header[1:]]
        assert printed == row, f"row {k}"


def test_events_and_moves_equal_the_cli_json(run):
    printed = json.loads(cli("simulate", "--scenario", SCENARIO, "--json").stdout)
    assert run.moves == printed["moves"]
    assert run.events == printed["events"]
    assert run.moves[0]["to"] == 1 and run.moves[0]["settled"]
    assert run.name.startswith("Paper experiment")


def test_params_set_and_rtol_are_the_cli_options(root):
    r = hydropos.simulate(scenario=str(root / SCENARIO), set=["F_c=50"], rtol=1e-6, sample_dt=1e-3)
    printed = json.loads(cli("simulate", "--scenario", SCENARIO, "--set", "F_c=50",
                             "--rtol", "1e-6", "--json").stdout)
    assert r.moves == printed["moves"]
    assert len(r.trajectory) == 301


@pytest.mark.parametrize("kwargs, args", [
    ({"set": ["F_c=-5"]}, ["--set", "F_c=-5"]),
    ({"rtol": 1e-20}, ["--rtol", "1e-20"]),
    ({"sample_dt": 0.0}, ["--sample-dt", "0"]),
    ({"duration": -1.0}, ["--duration", "-1"]),
])
def test_an_error_raises_with_the_cli_message(root, kwargs, args):
    p = cli("simulate", "--scenario", SCENARIO, *args, check=False)
    assert p.returncode != 0
    message = p.stderr.strip().removeprefix("error: ")
    with pytest.raises(hydropos.HydroposError) as e:
        hydropos.simulate(scenario=SCENARIO, **kwargs)
    assert str(e.value) == message
    assert isinstance(e.value, ValueError)


def test_a_missing_scenario_raises(tmp_path):
    with pytest.raises(hydropos.HydroposError, match="cannot read the scenario file"):
        hydropos.simulate(scenario=str(tmp_path / "none.toml"))


def test_the_gil_is_released_while_simulating(root):
    done = []
    t = threading.Thread(target=lambda: done.append(
        hydropos.simulate(scenario=str(root / SCENARIO), sample_dt=1e-3)))
    t.start()
    spins = 0
    while t.is_alive():
        spins += 1
    t.join()
    assert done and len(done[0].trajectory) == 301
    # with the GIL held for the whole run this thread could not have turned at all
    assert spins > 1000, spins


def test_a_sweep_equals_the_cli_csv(root, tmp_path):
    out = tmp_path / "sweep.csv"
    cli("sweep", "--scenario", SCENARIO, "--vary", "F_c=50,100,150", "--csv", out)
    df = hydropos.sweep(scenario=str(root / SCENARIO), vary=["F_c=50,100,150"])
    pd.testing.assert_frame_equal(df, pd.read_csv(out))
    assert list(df["F_c"]) == [50, 100, 150]
    with pytest.raises(hydropos.HydroposError, match="F_c"):
        hydropos.sweep(scenario=str(root / SCENARIO), vary=["F_c=1:2"])


def test_the_modes_equal_the_cli_json(root):
    printed = json.loads(cli("modes", "--scenario", "assets/scenarios/paper_damper.toml",
                             "--at", "0.05", "--json").stdout)
    m = hydropos.modes(scenario=str(root / "assets/scenarios/paper_damper.toml"), at=0.05)
    assert m == printed
    assert m["modes"] and "freq_hz" in m["modes"][0]
    p = cli("modes", "--scenario", SCENARIO, "--at", "5", check=False)
    with pytest.raises(hydropos.HydroposError) as e:
        hydropos.modes(scenario=SCENARIO, at=5.0)
    assert str(e.value) == p.stderr.strip().removeprefix("error: ")
