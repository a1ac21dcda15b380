"""Geometry sweeps on Dask: each cell equals the single-geometry commands, and a killed run or
a lost worker leaves the same dataset as an uninterrupted run."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from parallelgrasp.cli import main
from parallelgrasp.errors import InvalidInput
from parallelgrasp.synthesis import make_sweep, parse_vary
from parallelgrasp.synthesis.store import DONE
from parallelgrasp.synthesis.sweep import value_text

SOURCE = Path(__file__).resolve().parents[1] / "src"

# A 2 x 2 sweep with one impossible geometry (object wider than the palm) and a tiny spring
# grid: every path of a cell (valid, invalid, searched) in a few seconds of work.
VARY = ["--vary", "palm_diameter=1.8:2.4:2", "--vary", "object_diameter=0.75:2.1:2"]
SMALL = ["--resolution", "13"]
SPRINGS = ["--search", "springs", "--steps", "K2=2,K3=2,delta2=2,delta3=2,r=3"]
# The sweep of the kill tests: eight geometries, each about a second with the spring search.
KILL_VARY = ["--vary", "palm_diameter=1.7:2.5:4", "--vary", "distal_length=0.6:0.8:2"]


def run_json(capfd, *argv):
    status = main(list(argv) + ["--json"])
    out, err = capfd.readouterr()
    assert status == 0, err
    return json.loads(out)


def run_error(capfd, *argv):
    status = main(list(argv))
    _, err = capfd.readouterr()
    assert status == 2
    assert err.count("\n") == 1, err  # one line, no traceback
    return err


def kill_sweep():
    return make_sweep(None, {}, [parse_vary(KILL_VARY[1]), parse_vary(KILL_VARY[3])])


def stored(folder: Path):
    """Every variable and attribute of a sweep's store."""
    import xarray as xr

    with xr.open_zarr(folder / "synthesis.zarr", consolidated=False) as dataset:
        return dataset.load()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The kill tests' sweep, uninterrupted, in this process (no Dask)."""
    out = tmp_path_factory.mktemp("reference")
    command = ["synthesize", *KILL_VARY, *SMALL, *SPRINGS, "--out", str(out), "--workers", "0"]
    assert main([*command, "--json"]) == 0
    return stored(out)


# ---------------------------------------------------------------------------------------------
# parsing and checks before any work


def test_vary_parses_ends_included_and_refuses_bad_ranges():
    assert parse_vary("palm_diameter=1:2:5").values == (1.0, 1.25, 1.5, 1.75, 2.0)
    assert parse_vary("finger_count=3:3:1").values == (3.0,)
    for bad in ("palm_diameter", "palm_diameter=1:2", "x=1:2:0", "x=2:1:3", "x=1:2:1", "x=a:2:3"):
        with pytest.raises(InvalidInput, match="--vary"):
            parse_vary(bad)
    assert value_text(4.0) == "4" and value_text(2.25) == "2.25"


def test_sweep_refuses_unknown_repeated_and_fixed_names(tmp_path):
    vary = parse_vary("palm_diameter=1.8:2.2:2")
    with pytest.raises(InvalidInput, match="no parameter 'palm'"):
        make_sweep(None, {}, [parse_vary("palm=1:2:2")])
    with pytest.raises(InvalidInput, match="varied twice"):
        make_sweep(None, {}, [vary, vary])
    with pytest.raises(InvalidInput, match="also fixed"):
        make_sweep(None, {"palm_diameter": "2"}, [vary])
    urdf = tmp_path / "hand.urdf"
    urdf.write_text("<robot/>")
    with pytest.raises(InvalidInput, match="needs a xacro model"):
        make_sweep(urdf, {}, [vary])
    sweep = make_sweep(None, {"distal_length": "0.7"}, [vary, parse_vary("finger_count=3:4:2")])
    assert sweep.shape == (2, 2) and sweep.size == 4
    assert sweep.parameters_at((1, 1)) == {
        "distal_length": "0.7", "palm_diameter": "2.2", "finger_count": "4"}  # fmt: skip


def test_command_line_errors_are_one_line(capfd, tmp_path):
    out = str(tmp_path / "o")
    base = ["synthesize", *VARY, *SMALL, "--out", out, "--workers", "0"]
    assert "--vary" in run_error(capfd, "synthesize", "--out", out)
    assert "--K2" in run_error(capfd, *base, *SPRINGS, "--K2", "1")
    assert "--search springs" in run_error(capfd, *base, *SPRINGS, "--actuation", "full")
    assert "--resume: nothing to resume" in run_error(capfd, *base, "--resume")
    assert "--workers" in run_error(capfd, *base[:-1], "0", "--scheduler", "tcp://127.0.0.1:1")
    assert run_json(capfd, *base)["computed"] == 3  # one of four is invalid
    assert "add --resume" in run_error(capfd, *base)
    other = ["synthesize", "--vary", "palm_diameter=1.8:2.4:3", "--vary", VARY[3], *SMALL]
    err = run_error(capfd, *other, "--out", out, "--workers", "0", "--resume")
    assert "different run: varied parameters" in err


# ---------------------------------------------------------------------------------------------
# every cell is what the single-geometry commands give


def test_every_cell_equals_workspace_and_explore_run_alone(capfd, tmp_path):
    from distributed import LocalCluster

    out = tmp_path / "sweep"
    # an existing cluster, reached by --scheduler (the warm-up then runs on its workers)
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address=None) as cluster:  # fmt: skip
        address = cluster.scheduler_address
        summary = run_json(capfd, "synthesize", *VARY, *SMALL, *SPRINGS, "--out", str(out),
                           "--scheduler", address)  # fmt: skip
    assert summary["parameters"] == ["palm_diameter", "object_diameter"]
    assert summary["values"] == [[1.8, 2.4], [0.75, 2.1]]
    assert summary["geometries"] == 4 and summary["computed"] == 3
    assert summary["workers"] == 2 and summary["scheduler"] == address
    assert 0 < summary["cpu_seconds"]  # this process's and the workers' CPU over the work
    assert [item["values"] for item in summary["invalid"]] == [
        {"palm_diameter": 1.8, "object_diameter": 2.1}]  # fmt: skip
    assert "wider than the palm" in summary["invalid"][0]["reason"]
    assert np.shape(summary["kinematic_count"]) == (2, 2)
    checked = 0
    for i, palm in enumerate(summary["values"][0]):
        for j, obj in enumerate(summary["values"][1]):
            if (i, j) == (0, 1):
                for key in ("kinematic_count", "feasible_percent", "best_percent", "best_design"):
                    assert summary[key][i][j] is None
                continue
            geometry = ["--set", f"palm_diameter={palm:g}", "--set", f"object_diameter={obj:g}"]
            alone = run_json(capfd, "workspace", "orientation", *SMALL, *geometry)
            assert summary["kinematic_count"][i][j] == alone["kinematic_count"]
            assert summary["feasible_count"][i][j] == alone["feasible_count"]
            assert summary["feasible_percent"][i][j] == alone["feasible_percent"]  # exact
            searched = run_json(capfd, "explore", "orientation", *SMALL, *geometry, *SPRINGS[2:])
            assert summary["best_percent"][i][j] == searched["best_percent"]
            best = {k: searched["best"][k] for k in summary["best_design"][i][j]}
            assert summary["best_design"][i][j] == best
            checked += 1
    assert checked == 3
    best = summary["best_geometry"]
    largest = max(v for row in summary["best_percent"] for v in row if v is not None)
    assert best["best_percent"] == largest
    assert summary["view_command"].startswith("parallelgrasp view orientation --set ")
    assert f"--ratio {best['best_design']['r']:.6g}" in summary["view_command"]
    assert (out / "feasible_palm_diameter_object_diameter.png").stat().st_size > 10_000
    assert json.loads((out / "summary.json").read_text())["best_percent"] == summary["best_percent"]


# ---------------------------------------------------------------------------------------------
# interruptions: the run killed, then a worker killed


def _cells(folder: Path) -> np.ndarray:
    import zarr

    try:
        return np.asarray(zarr.open_group(str(folder / "synthesis.zarr"), mode="r")["status"][...])
    except (FileNotFoundError, KeyError, ValueError, OSError):  # not created yet
        return np.zeros(0)


def test_a_killed_run_resumes_without_recomputing(capfd, tmp_path, reference):
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "parallelgrasp", "synthesize", *KILL_VARY, *SMALL, *SPRINGS,
               "--out", str(out), "--workers", "1", "--json"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(SOURCE)}
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    family = {}
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and process.poll() is None:
            for child in psutil.Process(process.pid).children(recursive=True):
                family[child.pid] = child  # the cluster's processes, to end after the kill
            status = _cells(out)
            if status.size and (status == DONE).sum() >= 2:
                break
            time.sleep(0.05)
        assert process.poll() is None, process.stderr.read().decode()[-2000:]
        os.kill(process.pid, signal.SIGKILL)
        process.wait(30)
    finally:
        for child in family.values():
            try:
                if child.is_running():
                    child.kill()
            except psutil.NoSuchProcess:
                pass
        process.stderr.close()
    written = _cells(out)
    done_before = int((written == DONE).sum())
    assert 2 <= done_before < written.size  # killed in the middle
    # resumed in this process: what is pending is read from the store, whatever runs it
    summary = run_json(capfd, "synthesize", *KILL_VARY, *SMALL, *SPRINGS, "--out", str(out),
                       "--workers", "0", "--resume")  # fmt: skip
    assert summary["computed"] == written.size - done_before  # nothing written is recomputed
    assert stored(out).identical(reference)
    assert _cells(out).tolist() == [[DONE] * 2] * 4


WORKER_LOSS = textwrap.dedent(
    """
    import json, os, signal, sys  # nothing that imports numba: the workers re-import this file

    def stats():  # the compiled search loop, in this worker: loaded from the cache or compiled
        import numba
        from parallelgrasp.design import kernel
        found = kernel._chunk_three.stats
        return {"hits": sum(found.cache_hits.values()), "misses": sum(found.cache_misses.values()),
                "numba_pool": numba.config.NUMBA_NUM_THREADS, "pid": os.getpid(),
                "malloc_trim": os.environ.get("MALLOC_TRIM_THRESHOLD_")}

    killed, records, found = {}, [], {}

    def on_result(index, record, client):
        records.append(record["threads"])
        if not killed:  # kill a worker that holds a geometry, once
            busy = {w: keys for w, keys in client.processing().items() if keys}
            address = sorted(busy)[0]
            killed.update(address=address, tasks=len(busy[address]),
                          pid=client.run(os.getpid, workers=[address])[address])
            os.kill(killed["pid"], signal.SIGKILL)
        else:  # the workers alive now (the killed one may not be removed yet: skip it)
            found["stats"] = client.run(stats, on_error="ignore")

    if __name__ == "__main__":
        from parallelgrasp.cli import build_parser
        from parallelgrasp.commands.options import parse_settings
        from parallelgrasp.commands.synthesize import settings_from_args
        from parallelgrasp.synthesis import make_sweep, parse_vary, synthesize

        args = build_parser().parse_args(sys.argv[1:])
        sweep = make_sweep(None, parse_settings(args.settings), [parse_vary(v) for v in args.vary])
        run = synthesize(sweep, settings_from_args(args, sweep), args.out, workers=2,
                         on_result=on_result)
        print(json.dumps({"killed": killed, "threads": records, "stats": found["stats"],
                          "computed": run.computed}))
    """
)


def test_a_lost_worker_is_replaced_and_the_dataset_is_the_same(tmp_path, reference):
    script = tmp_path / "lose_a_worker.py"
    script.write_text(WORKER_LOSS)
    env = {**os.environ, "PYTHONPATH": str(SOURCE), "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    env.pop("MALLOC_TRIM_THRESHOLD_", None)  # left here by an earlier test's own LocalCluster
    out = tmp_path / "lost"
    completed = subprocess.run(
        [sys.executable, str(script), "synthesize", *KILL_VARY, *SMALL, *SPRINGS,
         "--out", str(out)], env=env, capture_output=True, text=True, timeout=400,
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr[-3000:]
    report = json.loads(completed.stdout.splitlines()[-1])
    assert report["killed"]["tasks"] >= 1  # it was working on a geometry when it died
    assert report["computed"] == 8
    # one compute thread a task, numba's pool of each worker sized to its one thread
    assert all(t == {"numba": 1, "kernel": 1, "worker": 1} for t in report["threads"])
    for worker in report["stats"].values():
        assert worker["numba_pool"] == 1
        assert worker["misses"] == 0  # the cache was warm before any worker started
        assert worker["malloc_trim"] is None  # glibc's own trimming, not Dask's 64 kB
    assert any(worker["hits"] >= 1 for worker in report["stats"].values())
    assert report["killed"]["pid"] not in {w["pid"] for w in report["stats"].values()}
    assert stored(out).identical(reference)


def test_tasks_grow_to_the_target_time_and_shrink_at_the_end():
    from parallelgrasp.synthesis.run import IN_FLIGHT_PER_THREAD, MAX_BATCH, TASK_SECONDS, Batcher

    pending = [(i, j) for i in range(10) for j in range(10)]
    for threads, each in ((1, 0.01), (2, TASK_SECONDS / 3), (3, 10 * TASK_SECONDS)):
        batcher, tasks = Batcher(pending, threads), []
        while task := batcher.next():
            tasks.append(task)
            batcher.measured(len(task), each * len(task))
        assert [index for task in tasks for index in task] == pending  # once each, in order
        assert len(tasks[0]) == 1  # nothing timed yet
        wanted = min(MAX_BATCH, int(TASK_SECONDS / each))
        assert max(map(len, tasks)) == max(1, wanted)
        assert len(tasks[-1]) <= max(1, len(pending) // (threads * IN_FLIGHT_PER_THREAD))
        assert len(tasks[-1]) == 1  # the last ones are even shares of what is left
    assert Batcher([], 2).next() == []


def test_a_batch_write_equals_one_write_a_geometry(tmp_path):
    from parallelgrasp.synthesis.store import SweepStore, chunk_shape

    assert chunk_shape((13, 3)) == (13, 3) and chunk_shape((5000,)) == (1024,)
    assert chunk_shape((40, 40)) == (25, 40)
    sweep = kill_sweep()
    rng = np.random.default_rng(3)
    records = {}
    for index in sweep.indices():
        records[index] = {"kinematic_count": int(rng.integers(100)), "sample_count": 100,
                          "feasible_count": int(rng.integers(50)),
                          "feasible_percent": float(rng.random()), "singular_count": 0}  # fmt: skip
    records[(1, 1)] = {"error": "made up"}
    stores = []
    for name in ("one", "many"):
        store = SweepStore(tmp_path / name, sweep, None)
        store.create({"made": "up"})
        stores.append(store)
    for index, record in records.items():
        stores[0].write(index, record)
    stores[1].write_many(list(records), list(records.values()))
    assert stores[0].dataset().identical(stores[1].dataset())
    assert stores[1].invalid_reasons() == {(1, 1): "made up"}
    assert stores[1].dataset()["kinematic_count"].values[0, 0] == records[(0, 0)]["kinematic_count"]


def test_without_bokeh_the_dashboard_is_said_to_be_absent(monkeypatch):
    from parallelgrasp.synthesis import cluster

    monkeypatch.setattr(cluster, "has_bokeh", lambda: False)
    assert "bokeh is not installed" in cluster._dashboard(None, True)
