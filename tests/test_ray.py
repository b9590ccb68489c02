"""The Ray backend: the same reports and videos as a local run, faults, batching, no Ray.

These tests start their own local Ray instance with two CPUs (once for the
module) and stop it at the end; ``validate --ray`` uses the running instance.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import signal
import sys
import threading
import time

import executor_tasks
import pytest
from conftest import GESTURES, MOCAP
from executor_tasks import processes_titled

from gesturelab.simulate.cli import main, validate_main
from gesturelab.simulate.executor import WORKER_DIED, Outcome, RayCluster, run_tasks
from gesturelab.simulate.ray_backend import INSTALL_COMMAND, plan_batches, staged_package

#: Real clips of every kind: Bandai (some standing far from the origin), CMU at 120 Hz.
CLIP_NAMES = ("bandai_namco/dataset-1_byebye_normal_001.bvh",
              "bandai_namco/dataset-1_guide_normal_001.bvh",
              "bandai_namco/dataset-1_respond_normal_001.bvh",
              "bandai_namco/dataset-1_bow_sad_001.bvh",
              "cmu/cmu_daz_08_08.bvh", "cmu/cmu_daz_16_36.bvh")


@pytest.fixture(scope="module")
def ray_instance():
    ray = pytest.importorskip("ray")
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False,
             logging_level=logging.WARNING)
    ray.cloudpickle.register_pickle_by_value(executor_tasks)  # workers lack tests/ on the path
    yield ray
    ray.shutdown()


def _validate_json(tmp_path, name: str, *args: str) -> tuple[int, str]:
    out = tmp_path / f"{name}.json"
    code = validate_main([*args, "--json", str(out)])
    return code, out.read_text()


def test_the_sample_library_gives_the_same_json_as_a_local_run(ray_instance, tmp_path):
    local = _validate_json(tmp_path, "local", str(GESTURES))
    on_ray = _validate_json(tmp_path, "ray", str(GESTURES), "--ray")
    assert local[0] == on_ray[0] == 1  # the cross gesture's blend region
    assert on_ray[1] == local[1]


def _files(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


@pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture clips in {MOCAP}")
def test_real_clips_give_the_same_json_and_videos_as_a_local_run(ray_instance, tmp_path):
    lib = tmp_path / "mocap"
    for name in CLIP_NAMES:
        (lib / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(MOCAP / name, lib / name)
    small = ["--size", "160x120"]
    local = _validate_json(tmp_path, "local", str(lib), "--jobs", "2", "--render",
                           str(tmp_path / "a"), *small)
    on_ray = _validate_json(tmp_path, "ray", str(lib), "--ray", "--render", str(tmp_path / "b"),
                            *small)
    assert on_ray == local
    assert json.loads(local[1])["summary"]["takes"] == len(CLIP_NAMES)
    assert _files(tmp_path / "b") == _files(tmp_path / "a") != []


def test_validate_render_and_render_on_ray_write_what_a_local_run_writes(ray_instance, tmp_path):
    small = ["--size", "160x120"]
    local = _validate_json(tmp_path, "local", str(GESTURES), "--render", str(tmp_path / "a"),
                           *small)
    on_ray = _validate_json(tmp_path, "ray", str(GESTURES), "--render", str(tmp_path / "b"),
                            *small, "--ray")
    assert on_ray == local
    takes = [str(GESTURES / "wave"), str(GESTURES / "b_25" / "sweep_fast_big.gst")]
    assert main(["render", *takes, "--out", str(tmp_path / "c"), *small, "--ray"]) == 0
    names = _files(tmp_path / "a")
    assert len(names) == 2 * len(list(GESTURES.rglob("*.gst")))
    assert _files(tmp_path / "b") == names  # no temporary file left
    assert _files(tmp_path / "c") == ["sweep_fast_big.mp4", "sweep_fast_big.png", "wave.mp4",
                                      "wave.png"]
    for out in ("b", "c"):
        for n in _files(tmp_path / out):
            assert (tmp_path / out / n).stat().st_size > 1000


def test_a_worker_killed_mid_run_is_retried_and_every_take_reported(ray_instance, tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    for i in range(24):
        shutil.copy(GESTURES / "wave" / "wave.gst", lib / f"wave_{i:02d}.gst")
    local = _validate_json(tmp_path, "local", str(lib), "--blend-grid", "0")
    killed = []

    def kill_a_busy_worker():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not killed:
            busy = processes_titled("ray::run_batch")
            if busy:
                os.kill(busy[0], signal.SIGKILL)
                killed.append(busy[0])
            time.sleep(0.005)

    t = threading.Thread(target=kill_a_busy_worker)
    t.start()
    on_ray = _validate_json(tmp_path, "ray", str(lib), "--blend-grid", "0", "--ray")
    t.join()
    assert killed
    assert on_ray == local


def test_a_task_that_always_kills_its_worker_is_that_items_error_only(ray_instance):
    run = run_tasks(executor_tasks.die_on_three, list(range(6)), RayCluster(max_retries=1))
    assert run.outcomes[3].error.startswith(WORKER_DIED + " after 1 retries")
    assert [o for i, o in enumerate(run.outcomes) if i != 3] == \
        [Outcome(2 * i) for i in range(6) if i != 3]


def test_without_ray_the_flag_is_exit_2_with_the_install_command(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails, as when not installed
    assert validate_main([str(GESTURES / "wave"), "--ray"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and INSTALL_COMMAND in err and "Traceback" not in err
    assert main(["render", str(GESTURES / "wave"), "--ray"]) == 2
    assert INSTALL_COMMAND in capsys.readouterr().err


def test_an_address_that_is_a_path_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as e:
        validate_main(["--ray", str(GESTURES)])
    assert e.value.code == 2
    assert "expected a Ray address (auto, ray://host:port or host:port)" in capsys.readouterr().err


def test_small_takes_are_batched_and_big_ones_go_alone():
    costs = [10.0] * 100 + [5000.0]
    batches = plan_batches(costs, cpus=2, batch_cost=200.0)
    assert sorted(i for b in batches for i in b) == list(range(101))
    assert [i for b in batches for i in b] == list(range(101))  # in order
    assert batches[-1] == [100]
    assert all(sum(costs[i] for i in b) <= 200.0 for b in batches[:-1])
    assert len(batches) == 100 // 20 + 1
    # Few takes: at least four tasks per CPU, for balance.
    assert len(plan_batches([1.0] * 16, cpus=2, batch_cost=1e9)) == 8


def test_the_staged_package_imports_without_the_checkout(tmp_path):
    import subprocess

    staged_package(tmp_path)
    code = ("import gesturelab.simulate.executor as e, gesturelab.capture.bvh as b; "
            "print(e.__file__); print(b.__file__)")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, env={**os.environ, "PYTHONPATH": str(tmp_path)}, check=True)
    assert all(line.startswith(str(tmp_path)) for line in out.stdout.split())


def test_ctrl_c_cancels_the_tasks_in_flight_and_keeps_what_finished(ray_instance):
    run_tasks(executor_tasks.double, [1, 2], RayCluster())  # workers up
    timer = threading.Timer(1.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    run = run_tasks(executor_tasks.slow, list(range(60)), RayCluster(), batch=False)
    timer.cancel()
    assert run.interrupted and time.monotonic() - t0 < 8  # not the 9 s of the whole run
    done = [i for i, o in enumerate(run.outcomes) if o is not None]
    assert done and len(done) < 60 and all(run.outcomes[i] == Outcome(i) for i in done)
    assert run_tasks(executor_tasks.double, [5], RayCluster()).outcomes == (Outcome(10),)


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_existing_cluster_gets_the_code_shipped_and_gives_the_same_json(tmp_path):
    """``ray start --head`` (a one-node cluster), then ``validate --ray HOST:PORT`` on it."""
    import subprocess

    pytest.importorskip("ray")
    ray_cli = shutil.which("ray", path=os.path.dirname(sys.executable)) or shutil.which("ray")
    if ray_cli is None:
        pytest.skip("no ray command")
    import socket
    import tempfile

    port = _free_port()
    temp = tempfile.mkdtemp(prefix="rayt", dir="/tmp")  # short: Ray's sockets live under it
    head = subprocess.Popen([ray_cli, "start", "--head", "--block", f"--port={port}",
                             "--num-cpus=1", "--include-dashboard=false",
                             f"--ray-client-server-port={_free_port()}", f"--temp-dir={temp}"],
                            cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        run = "import sys; from gesturelab.simulate.cli import validate_main; " \
              "sys.exit(validate_main())"
        takes = [str(GESTURES / "wave"), str(GESTURES / "b_25")]
        local = subprocess.run([sys.executable, "-c", run, *takes, "--json", "-"],
                               capture_output=True, text=True, timeout=120)
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:  # the head takes a few seconds to come up
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            assert head.poll() is None, "ray start --head failed"
            time.sleep(0.5)
        time.sleep(3)
        on_cluster = subprocess.run([sys.executable, "-c", run, *takes,
                                     f"--ray=127.0.0.1:{port}", "--json", "-"],
                                    cwd=tmp_path, capture_output=True, text=True, timeout=180)
        assert on_cluster.returncode == local.returncode == 0, on_cluster.stderr
        assert on_cluster.stdout == local.stdout
    finally:
        head.terminate()  # `ray start --block` stops the cluster's processes on SIGTERM
        head.wait(timeout=60)
        shutil.rmtree(temp, ignore_errors=True)
