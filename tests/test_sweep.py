"""``python -m biped sweep``: sampling, the file it writes, the same bytes in-process and on a Dask cluster,
checks before work (options, numbers, paths, steps, memory), progress, stopping, a failed final write."""

import errno
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
import psutil
import pytest

from biped.engine import kernel, phases
from biped.analysis import sweep as sweep_module
from biped.analysis.batch import simulate_batch
from biped.errors import JumpError
from biped.sources import source_digest
from biped.engine.outcomes import OUTCOMES
from biped.cli.main import main
from biped.engine.jump import simulate
from biped.model.parameters import Parameters
from biped.analysis.sweep import longest_jump_steps, simulate_chunk
from biped.analysis.sweep_memory import CHUNK_BYTES_PER_JUMP, STEP_BYTES, jump_bytes, memory_needed
from biped.analysis.sweep_sampling import DEFAULT_RANGES, SAMPLED, sample

WIDE = ["--Ts", "0.1", "0.3", "--phi3", "-0.4", "0.4", "--phi2", "2.8", "3.5"]  # some jumps fail here
REPO = Path(__file__).resolve().parents[1]
PROGRESS = re.compile(r"sweep: \d+% \([\d,]+ of [\d,]+ jumps\) in \d+ s, about \d+ s left")


def same(a, b) -> bool:
    """Equal arrays, dtype included, NaN equal to NaN."""
    return a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")


def exit_status(argv) -> int:
    """``python -m biped ARGV``'s exit status, run in this process (argparse exits with SystemExit)."""
    try:
        return main(argv)
    except SystemExit as stop:
        return stop.code


def sweep_process(*args, **kwargs):
    """``python -m biped sweep ARGS`` in a subprocess (started in the repository), output captured."""
    return subprocess.run([sys.executable, "-m", "biped", "sweep", *map(str, args)], capture_output=True,
                          text=True, cwd=REPO, **kwargs)


def test_samples_lie_in_their_ranges_and_extend_with_n():
    values = sample(500, seed=4, ranges={"Ts": (0.15, 0.16)}, profile="mixed")
    for name in SAMPLED:
        lo, hi = {**DEFAULT_RANGES, "Ts": (0.15, 0.16)}[name]
        assert np.all((values[name] >= lo) & (values[name] <= hi)), name
    assert set(values["profile"]) == {"paper", "zero-force"}
    assert np.all(values["kappa_y"] == 0.8)
    first = sample(20, seed=4, ranges={"Ts": (0.15, 0.16)}, profile="mixed")
    assert all(np.array_equal(first[k], values[k][:20]) for k in first)
    assert not np.array_equal(sample(20, seed=5)["phi1"], sample(20, seed=4)["phi1"])


def test_samples_from_a_start_row_are_those_rows_of_the_whole_sequence():
    whole = sample(300, seed=9, profile="mixed")
    for start in (1, 7, 299):
        part = sample(300 - start, seed=9, profile="mixed", start=start)
        assert all(np.array_equal(part[k], whole[k][start:]) for k in whole), start


def test_writes_every_array_and_repeats_byte_for_byte(tmp_path, capsys):
    args = ["sweep", "--samples", "24", "--seed", "2", "--profile", "mixed"] + WIDE
    assert main(args + ["--output", str(tmp_path / "a.npz")]) == 0
    assert capsys.readouterr().err == ""  # one chunk: no progress line
    assert main(args + ["--output", str(tmp_path / "b.npz"), "--chunk-size", "5"]) == 0
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    out = capsys.readouterr()
    assert "wrote" in out.out
    lines = out.err.splitlines()  # chunks of 5 of 24 jumps: a line at 20, 41, 62, 83 %
    assert len(lines) == 4 and all(PROGRESS.fullmatch(line) for line in lines), out.err
    data = np.load(tmp_path / "a.npz")
    for name in SAMPLED + ("profile", "failure", "failure_time", "ok", "friction_ok") + OUTCOMES:
        assert data[name].shape == (24,), name
    failed = data["failure"] != ""
    assert 0 < failed.sum() < 24
    assert np.all(np.isnan(data["foot_horizontal_distance"][failed]))
    assert np.all(np.isfinite(data["foot_horizontal_distance"][~failed]))
    # every failure has its time (an unresolved jump's: when its error estimate is first beyond tol)
    assert np.all(np.isfinite(data["failure_time"][failed])) and np.all(np.isnan(data["failure_time"][~failed]))
    assert np.all(np.isfinite(data["integration_error"][~failed]))
    assert not np.any(data["ok"][failed])
    meta = json.loads(str(data["meta"]))
    assert meta["seed"] == 2 and meta["ranges"]["Ts"] == [0.1, 0.3] and meta["parameters"]["l1"] == 0.5
    assert meta["start"] == 0 and meta["samples"] == 24
    assert meta["code"] == {"biped": source_digest(), "numpy": np.__version__, "numba": numba.__version__}
    assert main(["sweep", "--samples", "24", "--seed", "3", "--output", str(tmp_path / "c.npz")] + WIDE) == 0
    assert (tmp_path / "c.npz").read_bytes() != (tmp_path / "a.npz").read_bytes()


def test_parts_of_a_sweep_concatenate_to_the_whole(tmp_path):
    args = ["sweep", "--seed", "5", "--profile", "mixed"] + WIDE
    assert main(args + ["--samples", "20", "--output", str(tmp_path / "whole.npz")]) == 0
    assert main(args + ["--samples", "8", "--output", str(tmp_path / "a.npz")]) == 0
    assert main(args + ["--samples", "12", "--start", "8", "--output", str(tmp_path / "b.npz")]) == 0
    whole, a, b = (np.load(tmp_path / f"{n}.npz") for n in ("whole", "a", "b"))
    assert json.loads(str(b["meta"]))["start"] == 8
    for name in whole.files:
        if name != "meta":
            assert same(np.concatenate([a[name], b[name]]), whole[name]), name


def test_local_dask_cluster_of_two_workers_writes_the_same_bytes(tmp_path):
    """Two worker processes, chunks of 7 of 30 (five tasks, the last short), against one chunk in-process."""
    args = ["--samples", 30, "--seed", 11, "--profile", "mixed"] + WIDE
    local = sweep_process(*args, "--output", tmp_path / "local.npz", "--scheduler", "local", "--workers", 2,
                          "--chunk-size", 7, timeout=120)
    assert local.returncode == 0, local.stderr
    assert all(PROGRESS.fullmatch(line) for line in local.stderr.splitlines()), local.stderr  # no Dask logs
    assert main(["sweep", *map(str, args), "--output", str(tmp_path / "here.npz")]) == 0
    assert (tmp_path / "local.npz").read_bytes() == (tmp_path / "here.npz").read_bytes()


def test_a_scheduler_address_runs_the_chunks_as_tasks_of_that_cluster(tmp_path):
    """``--scheduler tcp://...``: every chunk is a task of that scheduler; the bytes are the in-process ones."""
    distributed = pytest.importorskip("distributed")
    args = ["sweep", "--samples", "9", "--seed", "1", "--profile", "mixed"]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None,
                                  protocol="tcp://") as cluster, distributed.Client(cluster) as client:
        address = cluster.scheduler_address
        assert address.startswith("tcp://")
        assert main(args + ["--chunk-size", "4", "--scheduler", address, "--output", str(tmp_path / "d.npz")]) == 0
        prefixes = client.run_on_scheduler(lambda dask_scheduler: list(dask_scheduler.task_prefixes))
    assert any(p.startswith("biped-sweep") for p in prefixes), prefixes
    assert main(args + ["--output", str(tmp_path / "here.npz")]) == 0
    assert (tmp_path / "d.npz").read_bytes() == (tmp_path / "here.npz").read_bytes()


def test_workers_with_another_biped_are_refused_before_any_work():
    class Cluster:
        def __init__(self, digests):
            self.digests = digests

        def run(self, function):
            return self.digests

        def scheduler_info(self):
            return {"workers": {w: {"memory_limit": 10_000_000} for w in self.digests}}

    mine = sweep_module.code_identity()
    assert mine["biped"] == source_digest()  # one function (biped.sources)
    sweep_module.check_workers(Cluster({"tcp://a:1": mine}))
    for other in ({**mine, "biped": "0" * 64}, {**mine, "numpy": "1.0"}, {**mine, "numba": "0.1"}):
        with pytest.raises(ValueError, match=r"--scheduler: 1 of 2 workers \(first tcp://b:1\) run another biped"):
            sweep_module.check_workers(Cluster({"tcp://a:1": mine, "tcp://b:1": other}))
    with pytest.raises(ValueError, match="--chunk-size: a chunk of about 20 MB is more than a worker's memory"):
        sweep_module.check_workers(Cluster({"tcp://a:1": mine}), 20_000_000)
    with pytest.raises(ValueError, match="no worker"):
        sweep_module.check_workers(Cluster({}))


@pytest.mark.parametrize("args, option", [
    (["--samples", "0"], "--samples"),
    (["--samples", "many"], "--samples"),
    (["--samples", "1e3"], "--samples"),
    (["--samples", "3", "--Ts", "0.3", "0.2"], "--Ts"),
    (["--samples", "3", "--Ts", "0.0", "0.2"], "--Ts"),
    (["--samples", "3", "--Ts", "-0.1", "0.2"], "--Ts"),
    (["--samples", "3", "--Ts", "\u0660.\u0662", "0.3"], "--Ts"),  # Arabic-Indic digits: float() reads 0.2
    (["--samples", "3", "--Ts", "0.2_0", "0.3"], "--Ts"),  # float() reads 0.2
    (["--samples", "3", "--phi1", "nan", "1"], "--phi1"),
    (["--samples", "3", "--phi1", "-inf", "1"], "--phi1"),
    (["--samples", "3", "--kappa-y", "0.8"], "--kappa-y"),
    (["--samples", "3", "--profile", "flat"], "--profile"),
    (["--samples", "3", "--dt", "-1"], "--dt"),
    (["--samples", "3", "--chunk-size", "0"], "--chunk-size"),
    (["--samples", "3", "--seed", "-1"], "--seed"),
    (["--samples", "3", "--seed", "\u0663"], "--seed"),
    (["--samples", "3", "--workers", "2"], "--workers"),
    (["--samples", "3", "--scheduler", "local", "--workers", "0"], "--workers"),
    (["--samples", "3", "--scheduler", " "], "--scheduler"),
    (["--samples", "3", "--scheduler", "no-port"], "--scheduler"),
    (["--samples", "1000000000000", "--scheduler", "local"], "--samples"),  # before a cluster starts
    (["--samples", "3", "--Ts", "100", "100"], "--Ts"),  # beyond the parameters' bound
    (["--samples", "3", "--Ts", "6.9", "6.9", "--dt", "1e-4"], "--Ts"),  # 338,101 steps, x 3 beyond MAX_STEPS
    (["--samples", "3", "--Ts", "0.1", "9", "--dt", "1e-4", "--profile", "mixed"], "--dt"),
    (["--samples", "3", "--Ts", "0.2", "0.2", "--dt", "1e-6"], "--dt"),
    (["--samples", "1000000000000"], "--samples"),  # memory
])
def test_bad_options_exit_2_with_one_line_naming_the_option(tmp_path, capsys, args, option):
    output = tmp_path / "s.npz"
    started = time.perf_counter()
    assert exit_status(["sweep", "--output", str(output), *args]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and option in lines[0], err
    assert not output.exists() and not list(tmp_path.iterdir())
    assert time.perf_counter() - started < 20  # refused before any work


def test_memory_estimate_is_in_the_message_and_comes_before_any_allocation(capsys, tmp_path):
    started = time.perf_counter()
    assert main(["sweep", "--samples", "1000000000000", "--output", str(tmp_path / "s.npz")]) == 2
    err = capsys.readouterr().err
    assert re.search(r"need about \d[\d.]* (TB|PB) of memory", err) and err.count("\n") == 1, err
    assert time.perf_counter() - started < 5


def test_working_memory_per_jump_is_not_below_the_measured_peak():
    """A fresh process's peak resident size grows by at most :data:`CHUNK_BYTES_PER_JUMP` a jump over one
    chunk of 2,000 (after a chunk of 50 has imported and compiled everything). Resident size, not
    tracemalloc, so that memory a compiled engine allocates counts too."""
    script = (
        "import resource\n"
        "from biped.model.parameters import Parameters\n"
        "from biped.analysis.sweep import DEFAULT_RANGES, simulate_chunk\n"
        "simulate_chunk(Parameters(), 0, DEFAULT_RANGES, 'mixed', 0, 50)\n"
        "before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
        "simulate_chunk(Parameters(), 0, DEFAULT_RANGES, 'mixed', 50, 2000)\n"
        "print((resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) * 1024 / 2000)\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert run.returncode == 0, run.stderr
    assert float(run.stdout) <= CHUNK_BYTES_PER_JUMP, run.stdout


def test_the_step_bound_is_the_single_jumps():
    """The sweep refuses a range exactly when its longest jump would fail as too-many-steps in the kernel
    and in the single path: the count is biped.engine.kernel.planned_steps, the bound biped.engine.phases'."""
    dt = 1e-4
    simulate_batch(Parameters(), Ts=[0.2])  # compiled (or loaded) before anything is timed
    simulate(Parameters())
    for name in ("paper", "zero-force"):
        end = 1.0 if name == "paper" else -1.0
        # the largest Ts (to 0.1 ms, below 10 s) whose jump stays within the bound, and the next one
        within, beyond = 1, 100_000
        assert phases.over_step_bound(kernel.planned_steps(beyond * 1e-4, end, dt, 9.81))
        while beyond - within > 1:
            k = (within + beyond) // 2
            within, beyond = (within, k) if phases.over_step_bound(kernel.planned_steps(k * 1e-4, end, dt, 9.81)) \
                else (k, beyond)
        Ts = within * 1e-4
        for Ts, beyond in ((Ts, False), (Ts + 1e-4, True)):
            assert longest_jump_steps({"Ts": (0.1, Ts)}, name, dt) == kernel.planned_steps(Ts, end, dt, 9.81)
            refused = False
            try:
                sweep_module.check_options(3, 0, {**DEFAULT_RANGES, "Ts": (0.1, Ts)}, name, dt, 10)
            except ValueError as error:
                refused = "--Ts/--dt" in str(error) and "more than a jump may take" in str(error)
            params = Parameters(Ts=Ts, dt=dt, profile=name)
            started = time.perf_counter()
            batch = simulate_batch(params, Ts=[Ts], profile=[name])
            with pytest.raises(JumpError) as raised:  # these long stances fail anyway; the question is how
                simulate(params)
            assert time.perf_counter() - started < 10  # neither runs a jump of a million steps
            assert refused == beyond == (batch.failure[0] == "too-many-steps"), (name, Ts)
            assert beyond == ("more than 1000000 RK4 steps" in str(raised.value)), (name, Ts, raised.value)


def test_a_range_beyond_the_bound_is_refused_at_once_in_a_fresh_process(tmp_path):
    """``--Ts 100 100`` (issue 10: "must not run for minutes"): exit 2 and one line, in seconds."""
    started = time.perf_counter()
    run = sweep_process("--samples", 1000, "--Ts", 100, 100, "--output", tmp_path / "s.npz", timeout=60)
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and "--Ts" in run.stderr, run.stderr
    assert time.perf_counter() - started < 20 and not list(tmp_path.iterdir())


def test_failed_jumps_in_a_sweep_do_no_further_work():
    """Jumps of 328,301 RK4 steps at dt (Ts = 6.7 s at dt = 0.1 ms, within the bound) whose stance fails
    within its first steps: 60 of them take well under a second, where running each would take seconds."""
    ranges = {**DEFAULT_RANGES, "Ts": (6.7, 6.7)}
    params = Parameters(dt=1e-4)
    simulate_chunk(params, 0, ranges, "paper", 0, 2)  # compiled or loaded
    started = time.perf_counter()
    arrays = simulate_chunk(params, 0, ranges, "paper", 0, 60)
    seconds = time.perf_counter() - started
    assert set(arrays["failure"]) <= {"singular-stance", "non-finite-stance"}, set(arrays["failure"])
    assert np.all(arrays["failure_time"] < 1.0) and np.all(arrays["dt_used"] == 1e-4)  # no refinement
    assert seconds < 2.0, seconds


def test_a_running_jump_holds_at_most_step_bytes_a_step():
    """:data:`STEP_BYTES` against a fresh process's peak resident size (one Numba thread) over one jump of
    98,001 RK4 steps at dt (Ts = 0.2 s, dt = 10 us; accepted at dt, so its two passes hold 3 x the steps)."""
    script = (
        "import sys\n"
        "from biped.analysis.batch import simulate_batch\n"
        "from biped.model.parameters import Parameters\n"
        "def status(key):\n"
        "    return next(int(l.split()[1]) * 1024 for l in open('/proc/self/status') if l.startswith(key))\n"
        "simulate_batch(Parameters(), Ts=[0.2])\n"
        "open('/proc/self/clear_refs', 'w').write('5')  # VmHWM from here\n"
        "before = status('VmRSS:')\n"
        "r = simulate_batch(Parameters(dt=1e-5), Ts=[0.2])\n"
        "print(status('VmHWM:') - before, r.failure[0] or 'ok', r.dt_used[0])\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=REPO, timeout=120,
                         env={**os.environ, "NUMBA_NUM_THREADS": "1"})
    if run.returncode != 0 and "clear_refs" in run.stderr:
        pytest.skip("no /proc/self/clear_refs here: " + run.stderr.strip().splitlines()[-1])
    assert run.returncode == 0, run.stderr
    grown, status, dt_used = run.stdout.split()
    steps = kernel.planned_steps(0.2, 1.0, 1e-5, 9.81)
    assert status == "ok" and float(dt_used) == 1e-5, run.stdout
    assert 3 * steps * 296 < int(grown) <= 3 * steps * STEP_BYTES, (int(grown) / (3 * steps), run.stdout)
    assert jump_bytes(steps) >= 3 * steps * STEP_BYTES  # what the estimate counts for it


def test_the_memory_estimate_counts_the_running_jumps(monkeypatch, capsys, tmp_path):
    """The default range's jumps (981 RK4 steps at dt) fit in 400 MB; those at dt = 10 us (98,001) do
    not: up to 500 MB each while they run (:func:`biped.analysis.sweep.jump_bytes`), refused before any work."""
    monkeypatch.setattr(sweep_module, "available_memory", lambda: 400_000_000)
    small = memory_needed(10, 5000, 324, 1, longest_jump_steps(DEFAULT_RANGES, "paper", 1e-3), 2)
    large = memory_needed(10, 5000, 324, 1, longest_jump_steps(DEFAULT_RANGES, "paper", 1e-5), 2)
    assert small["chunk"] < 40_000_000 and large["chunk"] > 2 * 400_000_000
    assert main(["sweep", "--samples", "10", "--dt", "1e-5", "--output", str(tmp_path / "s.npz")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--Ts/--dt" in err and "holds up to 500 MB while it runs" in err, err
    assert not list(tmp_path.iterdir())


def test_negative_range_bounds_are_numbers(tmp_path):
    output = tmp_path / "neg.npz"
    assert main(["sweep", "--samples", "4", "--phi3", "-1e-1", "-.05", "--output", str(output)]) == 0
    phi3 = np.load(output)["phi3"]
    assert np.all((phi3 >= -0.1) & (phi3 <= -0.05))


def test_long_values_are_cut_in_messages(tmp_path):
    run = sweep_process("--samples", 3, "--output", tmp_path / "s.npz", "--profile", "x" * 20_000)
    assert run.returncode == 2 and len(run.stderr) < 300 and "xxx..." in run.stderr, run.stderr
    run = sweep_process("--samples", 3, "--output", tmp_path / "s.npz", "--Ts", "9" * 20_000, "1")
    assert run.returncode == 2 and len(run.stderr) < 300, run.stderr[:300]


# -- the output path, checked before any work ---------------------------------------------------------
def _refused(capsys, output, expected):
    started = time.perf_counter()
    assert exit_status(["sweep", "--samples", "3", "--output", str(output)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--output" in lines[0] and expected in lines[0], err
    assert time.perf_counter() - started < 20


def test_output_that_is_a_directory_is_refused(tmp_path, capsys):
    assert main(["sweep", "--samples", "2", "--output", str(tmp_path)]) == 2
    assert "--output" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["", " "])
def test_empty_output_is_refused(name, capsys):
    _refused(capsys, name, "empty")


def test_output_with_a_trailing_slash_is_refused(tmp_path, capsys):
    _refused(capsys, f"{tmp_path}/new/", "names a folder")
    assert not (tmp_path / "new").exists()


def test_output_under_a_file_is_refused(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    _refused(capsys, tmp_path / "file" / "s.npz", "is a file, not a folder")
    _refused(capsys, tmp_path / "file" / "deeper" / "s.npz", "which is a file, not a folder")
    assert (tmp_path / "file").read_text() == "x"


def test_output_in_proc_is_refused(capsys):
    _refused(capsys, "/proc/sweep.npz", "cannot write")


def test_output_name_too_long_is_refused_and_the_longest_is_written(tmp_path, capsys):
    """The file is staged under its own name (biped.io.outputs): no temporary suffix to make room for."""
    limit = os.pathconf(tmp_path, "PC_NAME_MAX")
    _refused(capsys, tmp_path / ("a" * (limit - 3) + ".npz"), f"longer than the filesystem's {limit}")
    assert not list(tmp_path.iterdir())
    longest = tmp_path / ("a" * (limit - 4) + ".npz")
    assert main(["sweep", "--samples", "2", "--output", str(longest)]) == 0
    assert [p.name for p in tmp_path.iterdir()] == [longest.name]


def test_device_node_is_never_replaced(tmp_path, capsys):
    node = tmp_path / "null"
    try:
        os.mknod(node, 0o666 | 0o020000, os.makedev(1, 3))  # a character device like /dev/null
    except (PermissionError, OSError):
        node = Path("/dev/null")
    _refused(capsys, node, "character device; it is never replaced")
    assert node.is_char_device()
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    _refused(capsys, fifo, "fifo")


def test_missing_folders_are_created_only_when_written(tmp_path):
    output = tmp_path / "new" / "deeper" / "s.npz"
    assert main(["sweep", "--samples", "2", "--output", str(output)]) == 0 and output.is_file()
    run = sweep_process("--samples", 3, "--Ts", "0.3", "0.2", "--output", tmp_path / "other" / "s.npz")
    assert run.returncode == 2 and not (tmp_path / "other").exists()  # the probe's folders removed


@pytest.fixture
def mounted(tmp_path):
    """Mount a tmpfs with the given options under tmp_path (skips where mounting is not allowed)."""
    points = []

    def mount(options):
        point = tmp_path / f"mount{len(points)}"
        point.mkdir()
        run = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(point)], capture_output=True)
        if run.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {run.stderr.decode().strip()}")
        points.append(point)
        return point

    yield mount
    for point in points:
        subprocess.run(["umount", str(point)], check=False)


def test_output_on_a_read_only_filesystem_is_refused(mounted, capsys):
    point = mounted("ro,size=1m")
    _refused(capsys, point / "s.npz", "read-only filesystem")
    _refused(capsys, point / "sub" / "s.npz", "read-only filesystem")


# -- nothing lost -------------------------------------------------------------------------------------
def test_a_full_disk_at_the_end_keeps_the_results_in_a_fallback(tmp_path, monkeypatch, capsys):
    """A real full disk (a 16 kB tmpfs the file does not fit in) where mounting is allowed."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    point = tmp_path / "small"
    point.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(point)]).returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        monkeypatch.setattr("tempfile.tempdir", str(tmp_path))
        args = ["sweep", "--samples", "40", "--seed", "4"]
        assert main(args + ["--output", str(point / "s.npz")]) == 1
        err = capsys.readouterr().err.strip()
        fallback = tmp_path / f"s.unsaved-{os.getpid()}.npz"
        assert err.count("\n") == 0 and "No space left on device" in err and str(fallback) in err, err
        assert os.listdir(point) == []  # neither the file nor its temporary
    finally:
        subprocess.run(["umount", str(point)], check=False)
    assert main(args + ["--output", str(tmp_path / "reference.npz")]) == 0
    assert fallback.read_bytes() == (tmp_path / "reference.npz").read_bytes()


def test_a_failed_final_write_keeps_the_results_beside_it_when_the_temporary_folder_fails_too(
        tmp_path, monkeypatch, capsys):
    import biped.io.files

    real = biped.io.files.write_npz
    target = tmp_path / "out" / "s.npz"

    def full_disk(path, arrays):
        if Path(path) == target or Path(path).parent == tmp_path / "tmp":
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        real(path, arrays)

    monkeypatch.setattr(biped.io.files, "write_npz", full_disk)
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path / "tmp"))
    assert main(["sweep", "--samples", "6", "--output", str(target)]) == 1
    err = capsys.readouterr().err
    fallback = tmp_path / "out" / f"s.unsaved-{os.getpid()}.npz"
    assert str(fallback) in err and err.count("\n") == 1
    assert np.load(fallback)["phi1"].shape == (6,) and not target.exists()


# -- stopping -----------------------------------------------------------------------------------------
def _stop_after_first_progress(tmp_path, signum, *extra, group=False, ignored=None):
    """Start a long sweep, wait for its first progress line, send ``signum`` (to its whole process group
    if ``group``, as Ctrl-C in a terminal does); returns (rc, stderr lines, seconds, the process's children
    before the signal). ``ignored``: a signal the sweep starts with ignored (as under ``nohup``), sent
    first; the sweep must run on."""
    output = tmp_path / "s.npz"
    ignore = None if ignored is None else (lambda: signal.signal(ignored, signal.SIG_IGN))
    process = subprocess.Popen([sys.executable, "-m", "biped", "sweep", "--samples", "8000",
                                "--chunk-size", "200", "--output", str(output), *extra],
                               stderr=subprocess.PIPE, text=True, cwd=REPO, start_new_session=group,
                               preexec_fn=ignore)
    try:
        first = process.stderr.readline()
        assert PROGRESS.fullmatch(first.strip()), first
        children = psutil.Process(process.pid).children(recursive=True)
        if ignored is not None:
            process.send_signal(ignored)
            time.sleep(1.0)
            assert process.poll() is None, "the sweep took a signal it started with ignored"
        started = time.perf_counter()
        if group:
            os.killpg(process.pid, signum)
        else:
            process.send_signal(signum)
        rest = process.stderr.read()
        rc = process.wait(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    assert not output.exists() and not list(tmp_path.iterdir())  # no file, no temporary
    return rc, rest.strip().splitlines(), time.perf_counter() - started, children


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_a_signal_stops_an_in_process_sweep_at_once(tmp_path, signum):
    rc, lines, seconds, _ = _stop_after_first_progress(tmp_path, signum)
    assert rc == 128 + signum and seconds < 5
    name = signal.Signals(signum).name
    assert re.fullmatch(rf"python -m biped sweep: stopped by {name} after [\d.]+ s; nothing written", lines[-1]), lines


def test_a_signal_the_sweep_started_with_ignored_stays_ignored(tmp_path):
    """``nohup python -m biped sweep ...``: SIGHUP does nothing; SIGTERM still stops it."""
    rc, lines, seconds, _ = _stop_after_first_progress(tmp_path, signal.SIGTERM, ignored=signal.SIGHUP)
    assert rc == 128 + signal.SIGTERM and "stopped by SIGTERM" in lines[-1], lines


@pytest.mark.parametrize("signum, group", [(signal.SIGTERM, False), (signal.SIGINT, True)])
def test_a_signal_stops_every_worker_of_a_local_cluster(tmp_path, signum, group):
    """``kill PID`` and Ctrl-C (SIGINT to the whole process group: the workers ignore it, no tracebacks)."""
    rc, lines, seconds, children = _stop_after_first_progress(tmp_path, signum, "--scheduler", "local",
                                                              "--workers", "2", group=group)
    assert rc == 128 + signum and seconds < 10
    name = signal.Signals(signum).name
    assert f"stopped by {name}" in lines[-1] and all(PROGRESS.fullmatch(x) for x in lines[:-1]), lines
    assert len(children) >= 2  # the two workers (and their nannies' helpers)
    gone, alive = psutil.wait_procs(children, timeout=5)
    assert not alive, alive


def test_a_chunk_out_of_memory_is_one_line_and_no_file(tmp_path, monkeypatch, capsys):
    def no_memory(*args):
        raise MemoryError

    monkeypatch.setattr(sweep_module, "simulate_chunk", no_memory)
    assert main(["sweep", "--samples", "10", "--chunk-size", "4", "--output", str(tmp_path / "s.npz")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "rows 0 to 3 failed (out of memory)" in err and "--chunk-size" in err
    assert not list(tmp_path.iterdir())


def test_a_fifo_put_at_the_output_during_the_sweep_is_not_replaced(tmp_path, monkeypatch, capsys):
    target = tmp_path / "s.npz"
    real = sweep_module.run

    def run_then_fifo(*args, **kwargs):
        arrays = real(*args, **kwargs)
        os.mkfifo(target)
        return arrays

    monkeypatch.setattr(sweep_module, "run", run_then_fifo)
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path))
    assert main(["sweep", "--samples", "3", "--output", str(target)]) == 1
    err = capsys.readouterr().err
    assert "fifo" in err and f"s.unsaved-{os.getpid()}.npz" in err and err.count("\n") == 1, err
    assert target.is_fifo() and np.load(tmp_path / f"s.unsaved-{os.getpid()}.npz")["phi1"].shape == (3,)


def test_a_signal_during_the_output_check_leaves_no_probe(tmp_path, monkeypatch, capsys):
    """SIGTERM right after the check's probe file is made (the sweep's hold is armed): nothing is left."""
    import tempfile

    real = tempfile.mkstemp

    def probe_then_signal(*args, **kwargs):
        made = real(*args, **kwargs)
        if ".biped-probe-" in made[1]:
            os.kill(os.getpid(), signal.SIGTERM)
        return made

    monkeypatch.setattr(tempfile, "mkstemp", probe_then_signal)
    assert main(["sweep", "--samples", "3", "--output", str(tmp_path / "s.npz")]) == 128 + signal.SIGTERM
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "stopped by SIGTERM" in err and "nothing written" in err, err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_a_signal_during_the_final_write_waits_for_the_whole_file(tmp_path, monkeypatch, capsys, signum):
    """The sweep's hold (biped.io.signals.SignalHold, deferred) keeps the three signals from write_set's own."""
    import biped.io.files

    real = biped.io.files.write_npz
    target = tmp_path / "s.npz"

    def write_under_signal(path, arrays):
        os.kill(os.getpid(), signum)  # held until the file is in place
        real(path, arrays)

    monkeypatch.setattr(biped.io.files, "write_npz", write_under_signal)
    assert main(["sweep", "--samples", "3", "--output", str(target)]) == 128 + signum
    err = capsys.readouterr().err
    name = signal.Signals(signum).name
    assert err.count("\n") == 1 and f"stopped by {name}" in err and "was written whole" in err, err
    assert np.load(target)["phi1"].shape == (3,) and [p.name for p in tmp_path.iterdir()] == ["s.npz"]
