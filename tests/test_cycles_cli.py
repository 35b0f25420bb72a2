"""``wheelshimmy continue``: bad input exits 2 with one stderr line and
writes nothing; the equilibrium scan's E_max changes sign exactly between
the grid values that bracket each reported Hopf point; a short cycle branch
writes NetCDF, CSV and the diagram, and its stable cycles agree with the
long simulations it records (0.5 %)."""
import json

import numpy as np
import pytest
import xarray as xr

from wheelshimmy import cli


@pytest.mark.parametrize("argv, words", [
    (["continue", "cycles", "--model", "nope"], "--model"),
    (["continue", "equilibrium", "--range", "3:1"], "--range 3:1"),
    (["continue", "equilibrium", "--range", "1:x"], "--range 1:x"),
    (["continue", "equilibrium", "--set", "foo=1"], "--set foo=1"),
    (["continue", "equilibrium", "--set", "V0=-5"], "V0"),
    (["continue", "equilibrium", "--parameter", "bogus"], "--parameter bogus"),
    (["continue", "cycles", "--max-psi", "0"], "--max-psi"),
    (["continue", "equilibrium", "--plot", "x.png"], "--plot"),
    (["continue", "hopf-curve", "--parameter", "T"], "--parameter"),
    (["continue", "cycles", "--at", "4,x"], "--at 4,x"),
    (["continue", "cycles", "--distance", "0"], "--distance 0"),
])
def test_bad_input(tmp_path, capsys, argv, words):
    out = tmp_path / "c.nc"
    try:
        status = cli.main(argv + ["--out", str(out)])
    except SystemExit as exit_:         # an option's type check is argparse's (--model)
        status = exit_.code
    assert status == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and words in err and "Traceback" not in err
    assert not out.exists()


def test_equilibrium_scan(tmp_path, capsys):
    out = tmp_path / "eq.nc"
    assert cli.main(["continue", "equilibrium", "--model", "friction", "--parameter", "V0",
                     "--range", "50:3000:60", "--set", "T=4", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    data = xr.open_dataset(out)
    grid, E = data.V0.values, data.E_max.values
    crossings = [0.5 * (grid[i] + grid[i + 1]) for i in np.flatnonzero(np.diff(np.sign(E)))]
    values = [h["value"] for h in summary["hopf"]]
    assert len(values) == len(crossings) == 2
    step = grid[1] - grid[0]
    assert all(abs(v - c) < step / 2 for v, c in zip(values, crossings))
    assert [h["criticality"] for h in summary["hopf"]] == ["supercritical", "subcritical"]
    assert (tmp_path / "eq.csv").read_text().count("\n") >= 3


def test_short_cycle_branch(tmp_path, capsys):
    out = tmp_path / "cy.nc"
    assert cli.main(["continue", "cycles", "--model", "friction", "--parameter", "T",
                     "--range", "0.5:8:30", "--max-points", "4", "--simulate", "2", "--at", "5.452",
                     "--out", str(out), "--plot", str(tmp_path / "cy.png"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    data = xr.open_dataset(out)
    assert summary["points"] == data.sizes["point"] == 4
    assert list(data.T.values[data.label.values == "value"]) == pytest.approx([5.452], rel=1e-9)
    assert np.all(data.stable.values) and data.attrs["criticality"] == "supercritical"
    sim = np.isfinite(data.simulated_max_psi.values)
    assert sim.sum() == 2
    np.testing.assert_allclose(data.simulated_max_psi.values[sim], data.max_psi.values[sim],
                               rtol=5e-3)
    np.testing.assert_allclose(data.simulated_period.values[sim], data.period.values[sim],
                               rtol=5e-3)
    assert (tmp_path / "cy.png").stat().st_size > 1000 and (tmp_path / "cy.csv").exists()


def test_failed_shooting_is_one_line_status_1(tmp_path, capsys):
    """C_D = 30 in lb s at T = 4 in puts the high-speed Hopf point next to a
    Bautin point (l1 ~ -1e-5): the normal-form cycle at 1 % is far off and
    shooting fails; the command says so in one line, exit 1, nothing written."""
    out = tmp_path / "cy.nc"
    status = cli.main(["continue", "cycles", "--model", "friction", "--set", "T=4", "--set",
                       "C_D=30", "--hopf", "2", "--max-points", "3", "--simulate", "0",
                       "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 1 and len(err.strip().splitlines()) == 1 and "--distance" in err
    assert list(tmp_path.iterdir()) == []
