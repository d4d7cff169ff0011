"""Hostile but ordinary input (issue 12): bad output paths, interrupted and concurrent writes, a full disk,
numbers that overflow or are not ASCII decimals, repeated or empty options.

Writes are interrupted by killing a cheap writer process (:func:`biped.io.outputs.write_set` on files of a
few hundred kB) at random moments; the jump command writes its set with the same function. Tests that
mount a tmpfs (read-only, or a small one to fill) need root and are skipped otherwise, saying so.
"""

import errno
import json
import math
import os
import random
import signal
import socket
import stat
import subprocess
import sys
import time
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from biped.io import outputs
from biped.cli.args import UsageError, parse_number
from biped.cli.main import main
from biped.errors import JumpError
from biped.engine.jump import simulate
from biped.io.outputs import OutputError, check_output, leftovers, reading, recover, write_set
from biped.model.parameters import LIMITS, Parameters
from biped.io.files import write_atomically

SET = ("run.npz", "run.json", "run.rrd")


def cli(*args, cwd=None):
    """``python -m biped ARGS`` in a subprocess: (exit status, stdout, stderr lines)."""
    result = subprocess.run([sys.executable, "-m", "biped", *args], capture_output=True, text=True, cwd=cwd)
    return result.returncode, result.stdout, result.stderr.strip().splitlines()


def in_process(capsys, *args):
    """``main(ARGS)`` in this process (no interpreter start-up): (exit status, stdout, stderr lines)."""
    capsys.readouterr()
    try:
        code = main(list(args))
    except SystemExit as exit:  # argparse's own errors
        code = exit.code
    out, err = capsys.readouterr()
    return code, out, err.strip().splitlines()


def assert_refused(args, message, capsys=None):
    """Exit 2, one line naming the problem, and nothing simulated (the outcomes are printed after the jump).

    In a subprocess, or with ``capsys`` in this process (faster; warnings are errors in the tests).
    """
    code, out, err = cli(*args) if capsys is None else in_process(capsys, *args)
    assert code == 2, (code, out, err)
    assert len(err) == 1 and message in err[0], err
    assert len(err[0]) < 400, "a long value is echoed back"
    assert "takeoff" not in out and "Traceback" not in err[0]
    return err[0]


@contextmanager
def tmpfs(path: Path, options: str):
    """A tmpfs mounted at ``path`` (root only: skip otherwise, saying why)."""
    path.mkdir()
    try:
        result = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
                                capture_output=True, text=True)
    except FileNotFoundError:
        pytest.skip("no mount command on this machine")
    if result.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here (needs root, as in CI): {result.stderr.strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=True)


# -- check before work: bad output paths ---------------------------------------------------------
def test_check_output_accepts_a_new_nested_folder_and_creates_nothing(tmp_path):
    folder = tmp_path / "a" / "b"
    assert check_output(folder, SET) == folder
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("make, message", [
    (lambda d: (d / "file").write_text("x") and d / "file" / "out", "which is a file, not a folder"),
    (lambda d: (d / "file").write_text("x") and d / "file", "exists and is a file, not a folder"),
    (lambda d: Path("/proc/biped-out"), "cannot write in /proc"),
    (lambda d: Path("/proc/self/biped-out"), "cannot write in /proc/self"),
    (lambda d: d / ("n" * 256) / "out", "longer than the filesystem's 255 bytes"),
])
def test_bad_folders_are_refused(tmp_path, make, message):
    with pytest.raises(OutputError, match=message.replace("(", r"\(")) as error:
        check_output(make(tmp_path), SET)
    assert isinstance(error.value, ValueError) and "\n" not in str(error.value)


def test_empty_folder_and_names_are_refused(tmp_path):
    with pytest.raises(OutputError, match="empty path"):
        check_output("", SET)
    for name in ("", " ", "../up.npz", "/abs.npz", "a\0b"):
        with pytest.raises(OutputError):
            check_output(tmp_path, [name])


def test_names_within_the_limit_count_every_byte(tmp_path):
    limit = os.pathconf(tmp_path, "PC_NAME_MAX")
    check_output(tmp_path, ["x" * (limit - 5) + ".json"])  # exactly the limit: staged under its own name
    write_set(tmp_path, {"x" * (limit - 5) + ".json": lambda p: p.write_text("{}")})
    with pytest.raises(OutputError, match=f"{limit + 1} bytes, longer than the filesystem's {limit}"):
        check_output(tmp_path, ["x" * (limit - 4) + ".json"])
    with pytest.raises(OutputError, match="longer than"):  # é is two bytes
        check_output(tmp_path, ["é" * (limit // 2 - 1) + ".json"])  # fewer characters than bytes


def _fifo(path):
    os.mkfifo(path)


def _socket(path):
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(path))
    sock.close()


def _device(path):
    try:
        os.mknod(path, 0o600 | stat.S_IFCHR, os.makedev(1, 3))  # like /dev/null
    except PermissionError:
        pytest.skip("making a device node needs root")


@pytest.mark.parametrize("make, kind", [
    (lambda p: p.mkdir(), "a folder"), (_fifo, "a fifo"), (_socket, "a socket"), (_device, "a character device"),
    (lambda p: p.symlink_to("/etc/hostname"), "a symbolic link"),
])
def test_a_target_that_is_not_a_regular_file_is_never_replaced(tmp_path, make, kind):
    target = tmp_path / "run.rrd"
    make(target)
    mode = os.lstat(target).st_mode
    with pytest.raises(OutputError, match=f"run.rrd: exists and is {kind}; it is never replaced"):
        check_output(tmp_path, SET)
    with pytest.raises(OutputError):
        write_set(tmp_path, {name: lambda p: p.write_text("new") for name in SET})
    with pytest.raises(OutputError):
        write_atomically(target, lambda p: p.write_text("new"))
    assert os.lstat(target).st_mode == mode and sorted(p.name for p in tmp_path.iterdir()) == ["run.rrd"]


def test_read_only_filesystem_is_refused_before_work(tmp_path):
    with tmpfs(tmp_path / "ro", "ro,size=1m") as ro:
        with pytest.raises(OutputError, match="read-only filesystem"):
            check_output(ro / "out", SET)
        with pytest.raises(OutputError, match="read-only filesystem"):
            check_output(ro, SET)
        assert_refused(["jump", "--output", str(ro / "out")], "read-only filesystem")


@pytest.mark.parametrize("output, message", [
    ("", "--output: an empty path"),
    ("/proc/biped", "cannot write in /proc"),
    ("/etc/hostname/out", "is under /etc/hostname, which is a file"),
])
def test_jump_refuses_bad_output_before_the_simulation(output, message, capsys):
    assert_refused(["jump", "--output", output], message, capsys)


def test_jump_refuses_existing_non_files_and_long_names_before_the_simulation(tmp_path, capsys):
    (tmp_path / "config1.json").mkdir()
    assert_refused(["jump", "--output", str(tmp_path)], "config1.json: exists and is a folder")  # subprocess
    os.mkfifo(tmp_path / "r.rrd")
    assert_refused(["jump", "--output", str(tmp_path), "--name", "r"], "r.rrd: exists and is a fifo", capsys)
    assert stat.S_ISFIFO(os.lstat(tmp_path / "r.rrd").st_mode)
    limit = os.pathconf(tmp_path, "PC_NAME_MAX")
    assert_refused(["jump", "--output", str(tmp_path), "--name", "x" * (limit - 4)],  # .json: one byte too many
                   f"file name is {limit + 1} bytes", capsys)
    for name in ("", "  ", "a/b", "..", "\\x"):
        assert_refused(["jump", "--output", str(tmp_path), "--name", name], "--name:", capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["config1.json", "r.rrd"]


def test_odd_but_valid_paths_and_names_give_one_line_messages(tmp_path, capsys):
    line = assert_refused(["jump", "--output", str(tmp_path / ("d" * 5000))], "...", capsys)
    assert line.endswith("longer than the filesystem's 255 bytes")
    assert_refused(["jump", "--output", os.fsdecode(os.fsencode(str(tmp_path)) + b"/\xff")], "not valid UTF-8")
    assert_refused(["jump", "--output", str(tmp_path), "--name", "a\nb"], "--name: 'a\\nb' must be a plain", capsys)
    os.mkfifo(tmp_path / "a\nb")
    with pytest.raises(OutputError, match="^'.*a\\\\nb': exists and is a fifo"):  # repr: still one line
        check_output(tmp_path, ["a\nb"])


# -- numbers and names --------------------------------------------------------------------------------
@pytest.mark.parametrize("sets, message", [
    (["l0=1e308"], "l0: 1e+308 m is too large in magnitude (at most 100 m)"),
    (["m1=1e200", "l1=1e200"], "l1: 1e+200 m is too large"),
    (["m1=1e200"], "m1: 1e+200 kg is too large"),
    (["kappa_y=1e308"], "kappa_y: 1e+308 is too large in magnitude (at most 100)"),
    (["kappa_x=-1e3"], "kappa_x: -1000.0 is too large in magnitude"),
    (["g=1e5"], "g: 100000.0 m/s^2 is too large"),
    (["I2=1e300"], "I2: 1e+300 kg m^2 is too large"),
    (["Ts=1e9"], "Ts: 1000000000.0 s is too large"),
    (["phi1=1e17"], "phi1: 1e+17 rad is too large"),
    (["Ts=" + "9" * 400], "Ts: 9999999999"),  # beyond any float: not inf
    (["Ts=0.5", "Ts=0.1"], "--set Ts: given twice"),
    (["Ts=٠.٢"], "Ts: '٠.٢' is not a number"),
    (["Ts=0.2_0"], "Ts: '0.2_0' is not a number"),
    (["Ts= 0.2"], "Ts: ' 0.2' is not a number"),
    (["Ts=0x1p-2"], "is not a number"),
    (["Ts=２"], "is not a number"),  # a full-width digit
    (["Ts="], "Ts: '' is not a number"),
    (["Ts=" + "1" * 20000 + "x"], "Ts: '111111111111"),
    (["x" * 20000 + "=1"], "unknown parameter"),
    (["=1"], "expected NAME=VALUE"),
    (["profile=" + "x" * 20000], "profile: unknown profile 'xxxx"),
])
def test_bad_numbers_exit_2_with_one_short_line(tmp_path, capsys, sets, message):
    args = ["jump", "--output", str(tmp_path / "out")]
    for text in sets:
        args += ["--set", text]
    line = assert_refused(args, message, capsys)  # one line: no RuntimeWarning either
    if max(len(text) for text in sets) > 100:
        assert "..." in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("text, value", [("-1e-1", -0.1), ("+.5", 0.5), ("5.", 5.0), ("1E3", 1e3), ("0", 0.0),
                                         ("-0.0", -0.0), ("007", 7.0), ("nan", math.nan), ("-inf", -math.inf)])
def test_ascii_decimals_are_numbers(text, value):
    assert parse_number(text, "x") == value or (math.isnan(value) and math.isnan(parse_number(text, "x")))


@pytest.mark.parametrize("text", ["", " 1", "1 ", "1_000", "٣", "1e", "e3", ".", "-", "1.2.3", "0x10", "1e3.5",
                                  "infinit", "½", "1\n", "𝟏"])
def test_other_texts_python_may_read_are_not(text):
    with pytest.raises(UsageError, match="^x: .* is not a number"):
        parse_number(text, "x")


@pytest.mark.parametrize("name", sorted(LIMITS))
def test_each_limit_is_inclusive_and_names_the_parameter(name):
    limit = LIMITS[name]
    values = {"dt": {"Ts": 10.0}}.get(name, {})
    Parameters(**values, **{name: limit})  # the bound itself is a value
    for beyond in (limit * (1 + 1e-9), 1e308, -1e308):
        with pytest.raises(ValueError, match=f"^{name}: "):
            Parameters(**values, **{name: beyond})


@pytest.mark.parametrize("changes", [
    {"l0": 100.0}, {"l1": 100.0}, {"l3": 100.0}, {"m2": 1e4}, {"m3": 1e4}, {"I1": 1e8}, {"I3": 1e8},
    {"g": 1e3}, {"Ts": 10.0}, {"kappa_y": 100.0}, {"kappa_y": -100.0}, {"kappa_x": 100.0}, {"kappa_x": -100.0},
    {"phi1": 2 * math.pi}, {"phi2": -2 * math.pi}, {"phi3": 2 * math.pi},
    {"l0": 100.0, "l1": 100.0, "l2": 100.0, "l3": 100.0, "m0": 1e4, "m1": 1e4, "m2": 1e4, "m3": 1e4, "g": 1e3},
    {"m1": 1e-300}, {"l1": 1e-150}, {"I2": 1e-300},
])
def test_values_up_to_the_limits_give_a_jump_or_a_jump_error_never_a_warning(changes):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an overflow or an invalid value would be a RuntimeWarning
        try:
            trajectory = simulate(Parameters(**changes))
        except JumpError:
            return
    assert np.isfinite(trajectory.q).all() and np.isfinite(trajectory.qd).all()


def test_derived_inertia_that_underflows_is_refused():
    with pytest.raises(ValueError, match="^I1: the derived m1 l1\\^2 / 12"):
        Parameters(m1=5e-324, l1=1e-10)


def test_overflow_on_the_command_line_prints_no_warning_and_no_traceback():
    for sets in (["kappa_y=1e308"], ["m1=1e200", "l1=1e200"], ["Ts=0.2_0"]):  # a subprocess: all of stderr
        line = assert_refused(["jump", *(a for text in sets for a in ("--set", text))], sets[-1].split("=")[0])
        assert "Warning" not in line


# -- writing a set: interruptions, a full disk, concurrent writers ------------------------------------
WRITER = r"""
import os, sys
from biped.io.outputs import write_set
folder, token, size, count = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])

def contents(tag, name):
    return tag + b" " + name.encode() + b"\n", b"x" * size, b"\nend " + tag + b"\n"

def writer(tag, name):
    def write(path):
        with open(path, "wb") as file:
            head, body, tail = contents(tag, name)
            file.write(head)
            for i in range(0, len(body), 16384):  # many small writes: a kill can land anywhere in them
                file.write(body[i:i + 16384])
                file.flush()
            file.write(tail)
    return write

i = 0
while count == 0 or i < count:
    i += 1
    tag = f"{token}-{i}".encode()
    write_set(folder, {name: writer(tag, name) for name in ("run.npz", "run.json", "run.rrd")})
    if i == 1:
        print("ready", flush=True)
"""


def start_writer(folder, token, size=200_000, count=0):
    process = subprocess.Popen([sys.executable, "-c", WRITER, str(folder), token, str(size), str(count)],
                               stdout=subprocess.PIPE, text=True)
    assert process.stdout.readline().strip() == "ready"
    return process


def set_of(folder: Path) -> str:
    """The tag of the one complete set of files in ``folder``; fails if the files are mixed or partial."""
    visible = sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))
    assert visible == sorted(SET), visible
    tags = set()
    for name in SET:
        data = (folder / name).read_bytes()
        head, _, rest = data.partition(b"\n")
        tag, _, own = head.partition(b" ")
        assert own == name.encode() and data.endswith(b"\nend " + tag + b"\n"), f"{name} is partial"
        tags.add(tag.decode())
    assert len(tags) == 1, f"a mixed set: {tags}"
    return tags.pop()


@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT],
                         ids=["SIGKILL", "SIGTERM", "SIGINT"])
def test_a_killed_writer_leaves_one_complete_set(tmp_path, signum):
    rng = random.Random(signum)
    for trial in range(8):
        folder = tmp_path / f"trial{trial}"
        process = start_writer(folder, "w")
        try:
            time.sleep(rng.uniform(0.0, 0.06))
            process.send_signal(signum)
            process.wait(timeout=20)
        finally:  # a writer that outlived its signal (one started with SIGINT ignored, say) is not left running
            if process.poll() is None:
                process.kill()
                process.wait()
        assert process.returncode != 0
        if signum == signal.SIGKILL:
            if not (folder / outputs.JOURNAL).exists():  # killed outside the renames: whole as it is
                assert set_of(folder).startswith("w-")
            recover(folder)  # what a reader (reading()) or the next writer does first
        else:  # SIGTERM and SIGINT: the writer cleaned up itself
            assert process.returncode == -signum, process.returncode
        assert leftovers(folder) == []
        assert set_of(folder).startswith("w-")


def test_a_kill_between_two_renames_is_rolled_forward_by_the_next_reader(tmp_path):
    """The one window POSIX cannot close: SIGKILL after the first of the three renames."""
    write_set(tmp_path, {name: lambda p, n=name: p.write_text(f"old {n}") for name in SET})
    script = (
        "import os, signal, sys\n"
        "from biped.io import outputs\n"
        "real = os.replace\n"
        "def replace(src, dst):\n"
        "    real(src, dst)\n"
        "    if outputs.STAGING_PREFIX in str(src):\n"
        "        os.kill(os.getpid(), signal.SIGKILL)\n"
        "outputs.os.replace = replace\n"
        f"outputs.write_set({str(tmp_path)!r}, {{n: (lambda p, n=n: p.write_text('new ' + n)) for n in {SET!r}}})\n")
    assert subprocess.run([sys.executable, "-c", script]).returncode == -signal.SIGKILL
    assert (tmp_path / outputs.JOURNAL).exists()  # the marker a reader tells a half-committed set by
    assert sorted((tmp_path / n).read_text().split()[0] for n in SET) == ["new", "old", "old"]
    with reading(tmp_path):
        assert [(tmp_path / n).read_text() for n in SET] == [f"new {n}" for n in SET]
    assert leftovers(tmp_path) == []


def test_a_kill_while_staging_leaves_the_old_set_and_a_hidden_folder_the_next_writer_removes(tmp_path):
    write_set(tmp_path, {name: lambda p, n=name: p.write_text(f"old {n}") for name in SET})
    script = ("import os, signal\nfrom biped.io.outputs import write_set\n"
              "def die(p):\n    p.write_text('partial')\n    os.kill(os.getpid(), signal.SIGKILL)\n"
              f"write_set({str(tmp_path)!r}, {{n: die for n in {SET!r}}})\n")
    assert subprocess.run([sys.executable, "-c", script]).returncode == -signal.SIGKILL
    assert [(tmp_path / n).read_text() for n in SET] == [f"old {n}" for n in SET]
    assert [p.name[:len(outputs.STAGING_PREFIX)] for p in leftovers(tmp_path)] == [outputs.STAGING_PREFIX]
    write_set(tmp_path, {name: lambda p, n=name: p.write_text(f"new {n}") for name in SET})
    assert leftovers(tmp_path) == [] and [(tmp_path / n).read_text() for n in SET] == [f"new {n}" for n in SET]


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
@pytest.mark.parametrize("new_folder", [False, True], ids=["folder", "new-folder"])
def test_a_signal_during_the_checks_probe_leaves_no_probe_and_the_old_set(tmp_path, signum, new_folder):
    """The signal comes right after check_output's probe file (or probe folder) is made: write_set's hold
    defers it until the probe is removed, then the write stops as for a signal while staging."""
    folder = tmp_path / "new" / "out" if new_folder else tmp_path
    if not new_folder:
        write_set(folder, {name: lambda p, n=name: p.write_text(f"old {n}") for name in SET})
    script = ("import os, signal, sys, tempfile\nfrom biped.io import outputs\n"
              "real = tempfile.mkstemp if sys.argv[2] == 'file' else tempfile.mkdtemp\n"
              "def probe(*args, **kwargs):\n"
              "    made = real(*args, **kwargs)\n"
              "    if outputs._PROBE_PREFIX in str(made):\n"
              "        os.kill(os.getpid(), int(sys.argv[3]))\n"
              "    return made\n"
              "setattr(tempfile, real.__name__, probe)\n"
              "outputs.write_set(sys.argv[1], {n: lambda p: p.write_text('new') for n in sys.argv[4:]})\n")
    run = subprocess.run([sys.executable, "-c", script, str(folder), "folder" if new_folder else "file",
                          str(int(signum)), *SET], capture_output=True, text=True)
    assert run.returncode == -signum, run.stderr  # an uncaught KeyboardInterrupt ends the process by SIGINT
    if new_folder:
        assert list(tmp_path.iterdir()) == []  # no probe folder in the existing one, no folder it made
    else:
        assert leftovers(folder) == [] and [(folder / n).read_text() for n in SET] == [f"old {n}" for n in SET]


def test_a_target_made_a_fifo_meanwhile_stops_the_commit_and_the_journal_completes_it_later(tmp_path):
    write_set(tmp_path, {name: lambda p, n=name: p.write_text(f"old {n}") for name in SET})

    def race(path):  # another program turns a target into a fifo while the set is staged
        path.write_text(f"new {path.name}")
        (tmp_path / "run.rrd").unlink()
        os.mkfifo(tmp_path / "run.rrd")

    files = {n: (lambda p: p.write_text(f"new {p.name}")) for n in SET}
    with pytest.raises(OutputError, match="run.rrd: cannot complete the set .it is now a fifo"):
        write_set(tmp_path, {**files, "run.rrd": race})
    assert (tmp_path / outputs.JOURNAL).exists() and stat.S_ISFIFO(os.lstat(tmp_path / "run.rrd").st_mode)
    (tmp_path / "run.rrd").unlink()
    recover(tmp_path)
    assert [(tmp_path / n).read_text() for n in SET] == [f"new {n}" for n in SET] and leftovers(tmp_path) == []


def test_a_failed_write_leaves_the_old_set_and_no_folder_it_made(tmp_path):
    write_set(tmp_path, {name: lambda p, n=name: p.write_text(f"old {n}") for name in SET})

    def full(path):
        path.write_text("half")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    files = {"run.npz": lambda p: p.write_text("new"), "sub/deeper/x.json": lambda p: p.write_text("new"),
             "run.rrd": full}
    with pytest.raises(OSError) as error:
        write_set(tmp_path, files)
    assert error.value.errno == errno.ENOSPC
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(SET)
    assert (tmp_path / "run.npz").read_text() == "old run.npz"
    with pytest.raises(OSError):
        write_set(tmp_path / "new" / "folder", {"run.rrd": full})
    assert not (tmp_path / "new").exists()


def test_a_full_disk_leaves_the_old_set(tmp_path):
    with tmpfs(tmp_path / "small", "size=640k") as small:
        subprocess.run([sys.executable, "-c", WRITER, str(small), "old", "200000", "1"], check=True,
                       stdout=subprocess.DEVNULL)
        result = subprocess.run([sys.executable, "-c", WRITER, str(small), "new", "200000", "1"],
                                capture_output=True, text=True)
        assert result.returncode == 1 and "No space left on device" in result.stderr
        assert set_of(small) == "old-1" and leftovers(small) == []


def test_concurrent_writers_leave_one_complete_set_of_one_of_them(tmp_path):
    first = start_writer(tmp_path, "A", size=100_000, count=15)
    second = start_writer(tmp_path, "B", size=100_000, count=15)
    seen = set()
    while first.poll() is None or second.poll() is None:
        with reading(tmp_path):  # a reader meanwhile always sees a whole set
            seen.add(set_of(tmp_path)[0])
    assert first.returncode == 0 and second.returncode == 0
    assert set_of(tmp_path) in ("A-15", "B-15") and leftovers(tmp_path) == []
    assert seen <= {"A", "B"}


# -- the jump command's set -----------------------------------------------------------------------
def end_time_matches(folder: Path, name: str) -> float:
    """The .npz and .json of one jump agree (takeoff time + flight time = last sample)."""
    record = json.loads((folder / f"{name}.json").read_text())
    t = np.load(folder / f"{name}.npz")["t"]
    assert record["takeoff"]["t"] + record["flight_time"] == pytest.approx(t[-1], abs=1e-9)
    assert (folder / f"{name}.rrd").stat().st_size > 0
    return float(t[-1])


def test_two_jumps_into_one_folder_at_once_leave_one_of_them_whole(tmp_path):
    stances = (0.203, 0.19)  # s: two jumps that end at different times
    jumps = [subprocess.Popen([sys.executable, "-m", "biped", "jump", "--set", f"Ts={ts}", "--name", "run",
                               "--output", str(tmp_path)], stdout=subprocess.DEVNULL) for ts in stances]
    assert [p.wait(timeout=120) for p in jumps] == [0, 0]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(SET)
    end = end_time_matches(tmp_path, "run")
    ends = [simulate(Parameters(Ts=ts)).t[-1] for ts in stances]
    assert abs(ends[0] - ends[1]) > 1e-3 and min(abs(end - e) for e in ends) < 1e-9


def test_jump_on_a_full_disk_exits_1_and_keeps_the_old_set(tmp_path, monkeypatch, capsys):
    assert main(["jump", "--output", str(tmp_path)]) == 0
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    import biped.reports.recording

    def full(trajectory, path, name):
        Path(path).write_bytes(b"partial")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(biped.reports.recording, "save_recording", full)
    capsys.readouterr()
    assert main(["jump", "--config", "2", "--output", str(tmp_path), "--name", "config1"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "No space left on device" in err[0] and "keeps its previous files" in err[0]
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_jump_on_a_real_full_disk(tmp_path):
    with tmpfs(tmp_path / "small", "size=1600k") as small:  # one jump's set (~1.1 MB) fits, two do not
        code, _, err = cli("jump", "--output", str(small))
        assert code == 0
        before = {p.name: p.read_bytes() for p in small.iterdir()}
        code, _, err = cli("jump", "--config", "2", "--name", "config1", "--output", str(small))
        assert code == 1 and len(err) == 1 and "No space left on device" in err[0]
        assert {p.name: p.read_bytes() for p in small.iterdir()} == before


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_jump_interrupted_while_writing_keeps_the_old_set(tmp_path, signum):
    assert main(["jump", "--output", str(tmp_path)]) == 0
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    process = subprocess.Popen([sys.executable, "-m", "biped", "jump", "--config", "2", "--name", "config1",
                                "--output", str(tmp_path)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               text=True)
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(outputs.STAGING_PREFIX + "*/config1.rrd")):  # the .rrd is being written
        assert process.poll() is None and time.monotonic() < deadline, "the writer ended before its .rrd"
        time.sleep(0.001)
    process.send_signal(signum)
    err = process.communicate(timeout=60)[1].strip().splitlines()
    if signum == signal.SIGINT:
        assert process.returncode == 130 and err == ["python -m biped: interrupted"]
    else:
        assert process.returncode == -signum and err == []
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before  # hidden leftovers would show too


def test_recovery_removes_the_probes_of_writers_no_longer_running(tmp_path):
    """A SIGKILL during the folder check leaves its probe (it cannot be deferred); the next reader or
    writer removes it when its writer's process has ended, and leaves a running writer's alone."""
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    pid = int(dead.stdout)
    (tmp_path / f"{outputs._PROBE_PREFIX}{pid}-abc").write_text("")
    (tmp_path / f"{outputs._PROBE_PREFIX}{pid}-dir").mkdir()
    live = tmp_path / f"{outputs._PROBE_PREFIX}{os.getpid()}-xyz"
    live.write_text("")
    recover(tmp_path)
    assert leftovers(tmp_path) == [live]
