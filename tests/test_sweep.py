"""Sweeps (`wheelshimmy.sweep`): batch numbers against the per-point API,
parallel (Dask LocalCluster, process pool) against serial, kill and resume,
bad input."""
import logging
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from wheelshimmy import Parameters, ParameterError
from wheelshimmy.cli import main
from wheelshimmy.floquet import shimmy_exponents
from wheelshimmy.linear import shimmy_mode
from wheelshimmy.orbit import orbit_exponents
from wheelshimmy.sweep import StaleStoreError, local_executor, run_sweep, sweep

PAPER = Parameters.paper()
SHIMMY_AXES = {"C_D": [0.0, 20.0, 60.0], "V0": np.linspace(50.0, 3000.0, 23),
               "T": np.linspace(0.0, 8.0, 13)}


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "wheelshimmy", "sweep", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=120)


def assert_same(a: xr.Dataset, b: xr.Dataset):
    """Same dims, coordinates and values, float for float (NaN == NaN)."""
    assert a.sizes == b.sizes
    for name in a.coords:
        assert np.array_equal(a[name].values, b[name].values)
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        assert a[name].dims == b[name].dims
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name


# -- batch kernels against the per-point API -----------------------------------------

def test_shimmy_sweep_equals_shimmy_mode_per_point():
    """Every point of a C_D x T x V0 sweep, cut into chunks that split rows,
    against LAPACK on [B] (`shimmy_mode`), to 1e-12 relative to the modulus
    of the shimmy eigenvalue."""
    ds = sweep("shimmy", SHIMMY_AXES, chunk_points=37)
    assert ds["E_r"].dims == ("C_D", "T", "V0")
    for k, C_D in enumerate(SHIMMY_AXES["C_D"]):
        params = PAPER.replace(C_D=C_D)
        for j, T in enumerate(SHIMMY_AXES["T"]):
            for i, V0 in enumerate(SHIMMY_AXES["V0"]):
                mode = shimmy_mode(params, V0, T)
                scale = abs(complex(mode.E_r, mode.omega_s))
                assert abs(ds["E_r"].values[k, j, i] - mode.E_r) <= 1e-12 * scale
                assert abs(ds["omega_s"].values[k, j, i] - mode.omega_s) <= 1e-12 * scale
                assert abs(ds["E_max"].values[k, j, i] - mode.E_max) <= 1e-12 * scale
                assert ds["instability"].values[k, j, i] == mode.instability
    assert np.all(ds["status"].values == 0) and "flag_meanings" in ds["status"].attrs


def test_result_does_not_depend_on_the_chunking():
    whole = sweep("shimmy", SHIMMY_AXES, chunk_points=10**6)
    for chunk_points in (7, 23, 23 * 13 + 5):
        assert_same(sweep("shimmy", SHIMMY_AXES, chunk_points=chunk_points), whole)


def test_floquet_sweep_equals_shimmy_exponents_per_point():
    """E_max of a N0 x delta_N x omega x T x V0 sweep against
    `shimmy_exponents` at the same steps per period, to 1e-12 relative to
    max(|E_max|, 1/P) (1/P: a relative error of the Floquet multiplier)."""
    axes = {"N0": [2800.0, 3100.0], "delta_N": [250.0], "omega": [60.0, 130.0],
            "T": [2.0, 6.0], "V0": [600.0, 1500.0]}
    ds = sweep("floquet", axes, chunk_points=3)
    assert ds["E_max"].dims == ("N0", "delta_N", "omega", "T", "V0")
    assert np.all(ds["liouville_error"].values <= 1e-8)
    assert np.all(ds["status"].values == 0)
    for index in np.ndindex(ds["E_max"].shape):
        point = {d: float(ds[d].values[i]) for d, i in zip(ds["E_max"].dims, index)}
        steps = int(ds["n_steps"].values[index])
        ref = shimmy_exponents(PAPER.replace(N0=point["N0"]), point["V0"], point["T"],
                               point["delta_N"], point["omega"], "A", n_steps=steps)
        scale = max(abs(ref.e_max), point["omega"] / (2 * np.pi))
        assert abs(ds["E_max"].values[index] - ref.e_max) <= 1e-12 * scale, point


def test_orbit_sweep_equals_orbit_exponents_per_point():
    """E_max and F_x of an e1 x T x V0 sweep of the full model against
    `orbit.orbit_exponents` point by point (the same computation: equal)."""
    axes = {"e1": [0.0, 0.25], "T": [3.0, 4.5], "V0": [1500.0, 2200.0]}
    ds = sweep("orbit", axes, chunk_points=3)
    assert ds["E_max"].dims == ("e1", "T", "V0")
    assert np.all(ds["liouville_error"].values <= 1e-8)
    assert np.all(ds["status"].values == 0)
    for index in np.ndindex(ds["E_max"].shape):
        point = {d: float(ds[d].values[i]) for d, i in zip(ds["E_max"].dims, index)}
        ref = orbit_exponents(PAPER.replace(**point))
        assert ds["E_max"].values[index] == ref.e_max, point
        assert ds["F_x"].values[index] == ref.orbit.F_x, point
    assert np.all(ds["F_x"].values[0] == 0.0)          # the perfect wheel rolls steadily


# -- parallel against serial ----------------------------------------------------------

def test_dask_local_cluster_equals_serial():
    distributed = pytest.importorskip("distributed")
    serial = sweep("shimmy", SHIMMY_AXES, chunk_points=100)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None,
                                  silence_logs=logging.ERROR) as cluster, \
            distributed.Client(cluster) as client:
        with distributed.get_task_stream(client) as tasks:
            parallel = sweep("shimmy", SHIMMY_AXES, chunk_points=100, executor=client)
    xr.testing.assert_identical(parallel, serial)
    assert len({task["worker"] for task in tasks.data}) == 2


def test_process_pool_equals_serial(tmp_path):
    serial = sweep("shimmy", SHIMMY_AXES, chunk_points=250)
    with local_executor(2, dask=False) as pool:
        run = run_sweep("shimmy", SHIMMY_AXES, chunk_points=250, executor=pool,
                        out=tmp_path / "pool.nc")
    assert run.chunks_computed == run.chunks == 4
    xr.testing.assert_identical(run.dataset, serial)
    assert_same(xr.load_dataset(tmp_path / "pool.nc"), serial)


# -- resuming ---------------------------------------------------------------------------

def chunk_files(store):
    """chunk file name -> (inode, mtime, run id, start, stop)."""
    files = {}
    for path in sorted(store.glob("chunk-*.npz")):
        with np.load(path) as data:
            files[path.name] = (path.stat().st_ino, path.stat().st_mtime_ns, str(data["run"]),
                                int(data["start"]), int(data["stop"]))
    return files


def test_killed_sweep_resumes_and_computes_every_point_exactly_once(tmp_path):
    out = tmp_path / "kill.nc"
    store = tmp_path / "kill.nc.chunks"
    V0, T, C_D = "50:3000:250", "0:8:200", "0:50:20"
    args = ["shimmy", "--V0", V0, "--T", T, "--set", f"C_D={C_D}", "--chunk-points", 5000,
            "--out", out, "--keep-chunks"]
    n_chunks, n_points = 200, 250 * 200 * 20
    process = subprocess.Popen([sys.executable, "-m", "wheelshimmy", "sweep", *map(str, args)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while len(list(store.glob("chunk-*.npz"))) < 10:
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.005)
    os.kill(process.pid, signal.SIGKILL)
    process.communicate()
    assert not out.exists()
    first = chunk_files(store)
    assert 10 <= len(first) < n_chunks
    assert len({run for _, _, run, _, _ in first.values()}) == 1

    result = cli(*args)
    assert result.returncode == 0, result.stderr
    assert f"{n_chunks - len(first)} computed, {len(first)} already done" in result.stdout
    second = chunk_files(store)
    assert len(second) == n_chunks
    for name, record in first.items():
        assert second[name] == record            # not recomputed, not rewritten
    new_runs = {second[name][2] for name in second if name not in first}
    assert len(new_runs) == 1 and new_runs.isdisjoint(r[2] for r in first.values())
    ranges = sorted((start, stop) for _, _, _, start, stop in second.values())
    assert ranges[0][0] == 0 and ranges[-1][1] == n_points
    assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:]))   # a partition: each point once
    assert not list(store.glob(".*.tmp"))

    from wheelshimmy.sweep_cli import grid
    uninterrupted = sweep("shimmy", {"C_D": grid(C_D), "V0": grid(V0), "T": grid(T)},
                          chunk_points=5000)
    written = xr.load_dataset(out)
    assert_same(written, uninterrupted)
    assert written.attrs["sweep_digest"] == uninterrupted.attrs["sweep_digest"]

    again = cli(*args)
    assert again.returncode == 0 and "already complete" in again.stdout


def test_a_different_sweep_does_not_reuse_the_store(tmp_path):
    out = tmp_path / "s.nc"
    axes = {"V0": [100.0, 200.0, 300.0], "T": [1.0, 2.0]}
    run_sweep("shimmy", axes, chunk_points=2, out=out, keep_chunks=True)
    out.unlink()                                  # as if killed before the output was written
    with pytest.raises(StaleStoreError, match="different sweep"):
        run_sweep("shimmy", {**axes, "T": [1.0, 3.0]}, chunk_points=2, out=out)
    with pytest.raises(StaleStoreError):
        run_sweep("shimmy", axes, chunk_points=3, out=out)
    fresh = run_sweep("shimmy", {**axes, "T": [1.0, 3.0]}, chunk_points=2, out=out, resume=False)
    assert fresh.chunks_computed == fresh.chunks == 3
    assert not (tmp_path / "s.nc.chunks").exists()
    assert run_sweep("shimmy", {**axes, "T": [1.0, 3.0]}, chunk_points=2, out=out).from_output
    other = run_sweep("shimmy", axes, chunk_points=2, out=out)      # the file is of another sweep
    assert not other.from_output and other.chunks_computed == 3
    assert_same(xr.load_dataset(out), sweep("shimmy", axes))


def test_a_sweep_of_another_model_is_not_resumed(tmp_path):
    """The model variant is part of the sweep's definition: the store of a
    rolling-wheel sweep is refused for the paper's model and resumed for
    the rolling one; the Dataset names its model and has the rolling [B]'s
    numbers (`linear.stability_map`), not the paper's."""
    from wheelshimmy import models
    from wheelshimmy.linear import stability_map

    out = tmp_path / "s.nc"
    axes = {"V0": [100.0, 200.0, 300.0], "T": [1.0, 2.0]}
    rolling = models.get("rolling")
    run_sweep("shimmy", axes, chunk_points=2, out=out, keep_chunks=True, model=rolling)
    out.unlink()                                  # as if killed before the output was written
    with pytest.raises(StaleStoreError, match="different sweep"):
        run_sweep("shimmy", axes, chunk_points=2, out=out)
    resumed = run_sweep("shimmy", axes, chunk_points=2, out=out, model="rolling")
    assert resumed.chunks_computed == 0
    assert resumed.dataset.attrs["model_variant"] == "rolling"
    expected = stability_map(PAPER, axes["V0"], axes["T"], model=rolling)
    assert np.array_equal(resumed.dataset["E_r"].values, expected["E_r"].values)
    paper = stability_map(PAPER, axes["V0"], axes["T"])
    assert not np.array_equal(resumed.dataset["E_r"].values, paper["E_r"].values)


def test_a_damaged_chunk_file_is_deleted_and_recomputed(tmp_path):
    out = tmp_path / "d.nc"
    axes = {"V0": [100.0, 200.0, 300.0], "T": [1.0, 2.0]}
    run_sweep("shimmy", axes, chunk_points=2, out=out, keep_chunks=True)
    out.unlink()
    (tmp_path / "d.nc.chunks" / "chunk-00000001.npz").write_bytes(b"truncated")
    with pytest.raises(OSError, match="chunk-00000001.npz"):
        run_sweep("shimmy", axes, chunk_points=2, out=out)
    run = run_sweep("shimmy", axes, chunk_points=2, out=out)
    assert run.chunks_computed == 1
    assert_same(run.dataset, sweep("shimmy", axes))


# -- bad input ----------------------------------------------------------------------------

@pytest.mark.parametrize("quantity, axes, options, message", [
    ("eigen", {}, {}, "unknown quantity"),
    ("shimmy", {"foo": [1.0]}, {}, "unknown axis 'foo'"),
    ("shimmy", {"omega": [1.0]}, {}, "omega does not apply"),
    ("shimmy", {"V0": [300.0, 200.0]}, {}, "not strictly increasing"),
    ("shimmy", {"V0": []}, {}, "empty"),
    ("shimmy", {"T": [1.0, np.nan]}, {}, "non-finite"),
    ("shimmy", {"T": [[1.0, 2.0]]}, {}, "one-dimensional"),
    ("shimmy", {"V0": [0.0, 100.0]}, {}, "V0 = 0 in/s is out of range"),
    ("shimmy", {"K_s": [0.0, 750.0]}, {}, "at K_s = 0.0: K_s = 0.0 is out of range"),
    ("shimmy", {}, {"case": "B"}, "unknown option 'case'"),
    ("shimmy", {}, {"chunk_points": 0}, "chunk_points"),
    ("floquet", {"delta_N": [100.0]}, {}, "needs the axis omega"),
    ("floquet", {"delta_N": [100.0], "omega": [0.0, 50.0]}, {}, "omega = 0.0 rad/s"),
    ("floquet", {"delta_N": [-3200.0, 100.0], "omega": [50.0]}, {}, "normal load"),
    ("floquet", {"delta_N": [100.0], "omega": [50.0]}, {"case": "Z"}, "case = 'Z'"),
    ("floquet", {"delta_N": [100.0], "omega": [50.0], "K1v": [0.0, 1e-3]}, {"case": "B"},
     "K1v is set to 0 by case B"),
    ("floquet", {"delta_N": [100.0], "omega": [50.0]}, {"e_tol": -1.0}, "e_tol"),
    ("orbit", {"e2": [0.0, 0.1]}, {}, "at e2 = 0.1: e2 = 0.1: the rolling orbit"),
    ("orbit", {"delta_p": [0.5]}, {}, "a road wave"),
    ("orbit", {}, {"e_tol": 0.0}, "e_tol"),
    ("orbit", {}, {"case": "B"}, "unknown option 'case'"),
])
def test_bad_definitions_raise_a_parameter_error_before_computing(quantity, axes, options, message):
    with pytest.raises(ParameterError, match=message):
        sweep(quantity, axes, **options)


@pytest.mark.parametrize("args", [
    ["shimmy", "--V0", "1:2"],
    ["shimmy", "--V0", "50:3000:x"],
    ["shimmy", "--V0", "50:3000:1"],
    ["shimmy", "--T", "a,b"],
    ["shimmy", "--set", "C_D"],
    ["shimmy", "--set", "nope=1:2:3"],
    ["shimmy", "--set", "V0=100:200:3", "--V0", "100"],
    ["shimmy", "--set", "C_D=1,2", "--set", "C_D=3"],
    ["shimmy", "--case", "A"],
    ["shimmy", "--chunk-points", "0"],
    ["shimmy", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
    ["floquet", "--delta-N", "100"],
    ["floquet", "--delta-N", "100", "--omega", "50", "--e-tol", "-1"],
    ["orbit", "--case", "B"],
    ["orbit", "--set", "beta=0.01"],
    ["eigen"],
])
def test_cli_bad_input_exits_2_with_one_line(tmp_path, capsys, args):
    """In this process (`cli.main`, as the console script runs it); the
    kill-and-resume test runs the command as a subprocess."""
    try:
        status = main(["sweep", *args, "--out", str(tmp_path / "bad.nc")])
    except SystemExit as exit:
        status = exit.code
    stderr = capsys.readouterr().err
    assert status == 2
    assert "Traceback" not in stderr
    assert len(stderr.splitlines()) == 1, stderr
    assert not (tmp_path / "bad.nc").exists()
