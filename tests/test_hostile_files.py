"""Issue 20, files: inputs that are not regular files, too large, or also outputs; outputs
that are FIFOs, devices, directories, sockets or symlinks; study names that escape the
working directory; messages that name the file. Each case failed on the main branch
before the fix (a hang, "no such file", an overwritten input, a replaced FIFO, ...)."""

from __future__ import annotations

import errno
import json
import os
import socket
import stat
from pathlib import Path

import pytest

from contract import HANG_GUARD_S, assert_refused, run_in_process, run_subprocess
from sedmag.core.errors import OutputError
from sedmag.core.inputs import InputError, read_input
from sedmag.io.commit import STAGING_PREFIX, commit_files

SMALL = ["--sensors", "12", "--region-size", "25", "--planner", "zcurve"]
#: A field near Cambridge (UK), about 100 m x 100 m.
RING = [[0.1200, 52.2050], [0.1215, 52.2050], [0.1215, 52.2059], [0.1200, 52.2059],
        [0.1200, 52.2050]]
REGION = json.dumps({"type": "Polygon", "coordinates": [RING]})
DEPLOYMENT = b"1 0 0\n2 5 0\n3 0 5\n4 5 5\n"


def _fifo(path: Path) -> Path:
    os.mkfifo(path)
    return path


def _socket(path: Path) -> socket.socket:
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.bind(str(path))
    return s


# --- outputs that name an input ------------------------------------------------------

#: Every output flag of `run`, with a file name it accepts.
RUN_OUTPUTS = ["--json", "--trace", "--plot", "--estimates-geojson", "--path-geojson",
               "--kml", "--html", "--wpl", "--qgc-plan"]


@pytest.mark.parametrize("output", RUN_OUTPUTS)
@pytest.mark.parametrize("input_option", ["--region-geojson", "--deployment"])
def test_no_output_of_run_may_overwrite_an_input(tmp_path, output, input_option):
    name = "in.png" if output == "--plot" else "in.geojson"
    content = REGION.encode() if input_option == "--region-geojson" else json.dumps(
        {"type": "Feature", "properties": {"id": 1},
         "geometry": {"type": "Point", "coordinates": [0.1207, 52.2054]}}).encode()
    (tmp_path / name).write_bytes(content)
    args = ["run", "--quiet", "--planner", "zcurve", input_option, name, output, name]
    if input_option == "--deployment":
        args += ["--origin", "52.2054,0.1207"]
    before = set(os.listdir(tmp_path))
    code, _, stderr = run_in_process(args, tmp_path)
    assert_refused(code, stderr, before, tmp_path, f"is the {input_option} input")
    assert (tmp_path / name).read_bytes() == content


def test_the_issues_example_region_and_json_is_refused(tmp_path):
    (tmp_path / "r.geojson").write_text(REGION)
    code, _, stderr = run_in_process(["run", "--quiet", "--region-geojson", "r.geojson",
                                      "--json", "r.geojson"], tmp_path)
    assert_refused(code, stderr, {"r.geojson"}, tmp_path, "is the --region-geojson input")
    assert (tmp_path / "r.geojson").read_text() == REGION


def test_an_output_that_links_to_an_input_is_refused(tmp_path):
    (tmp_path / "d.txt").write_bytes(DEPLOYMENT)
    os.symlink("d.txt", tmp_path / "link.json")
    os.link(tmp_path / "d.txt", tmp_path / "hard.json")
    for out in ("link.json", "hard.json"):
        code, _, stderr = run_in_process(["run", "--quiet", "--planner", "zcurve",
                                          "--deployment", "d.txt", "--json", out], tmp_path)
        assert_refused(code, stderr, {"d.txt", "link.json", "hard.json"}, tmp_path,
                       "is the --deployment input")
    assert (tmp_path / "d.txt").read_bytes() == DEPLOYMENT


def test_sweep_rows_may_not_overwrite_the_deployment(tmp_path):
    (tmp_path / "d.txt").write_bytes(DEPLOYMENT)
    os.symlink("d.txt", tmp_path / "rows.jsonl")
    code, _, stderr = run_in_process(["sweep", "--quiet", "--planner", "zcurve", "--seeds",
                                      "1", "--deployment", "d.txt", "--rows", "rows.jsonl"],
                                     tmp_path)
    assert_refused(code, stderr, {"d.txt", "rows.jsonl"}, tmp_path, "--deployment input")


def test_a_study_report_may_not_overwrite_the_study_file(tmp_path):
    (tmp_path / "d.txt").write_bytes(DEPLOYMENT)
    (tmp_path / "report.md").write_text('[study]\nname = "s"\nseeds = 1\n[scenario]\n'
                                        'deployment = "d.txt"\n[[series]]\n'
                                        'planner = "zcurve"\n')
    before = set(os.listdir(tmp_path))
    code, _, stderr = run_in_process(["reproduce", "report.md", "--out", "."], tmp_path)
    assert_refused(code, stderr, before, tmp_path, "is the study file")


# --- inputs that are not regular files -----------------------------------------------

@pytest.mark.parametrize("kind", ["fifo", "directory", "socket"])
@pytest.mark.parametrize("option, name", [("--deployment", "d.txt"),
                                          ("--deployment", "d.geojson"),
                                          ("--region-geojson", "r.geojson")])
def test_run_refuses_an_input_that_is_not_a_regular_file(tmp_path, kind, option, name):
    path = tmp_path / name
    held = None
    if kind == "fifo":
        _fifo(path)
    elif kind == "directory":
        path.mkdir()
    else:
        held = _socket(path)
    try:  # a child with a timeout: a FIFO opened for reading would block for ever
        args = ["run", "--quiet", option, name] + (["--origin", "52.2,0.12"]
                                                   if name.endswith("geojson") else [])
        code, _, stderr = run_subprocess(args, tmp_path, timeout=HANG_GUARD_S)
    finally:
        if held is not None:
            held.close()
    expected = {"fifo": "a FIFO", "directory": "a directory", "socket": "a socket"}[kind]
    if kind == "directory" and option == "--region-geojson":
        expected = "directory"  # click's own check of the option (exit status 2)
    assert_refused(code, stderr, {name}, tmp_path, expected)
    assert "no such file" not in stderr


def test_sweep_refuses_a_fifo_deployment(tmp_path):
    _fifo(tmp_path / "d.txt")
    code, _, stderr = run_subprocess(["sweep", "--quiet", "--planner", "zcurve", "--seeds",
                                      "1", "--deployment", "d.txt"], tmp_path, timeout=HANG_GUARD_S)
    assert_refused(code, stderr, {"d.txt"}, tmp_path, "a FIFO")


def _study(tmp_path: Path, deployment: str, name: str = "s") -> Path:
    f = tmp_path / "s.toml"
    f.write_text(f'[study]\nname = "{name}"\nseeds = 1\n[scenario]\n'
                 f'deployment = "{deployment}"\n[[series]]\nplanner = "zcurve"\n')
    return f


def test_a_study_whose_deployment_is_a_fifo_is_refused_and_does_not_hang(tmp_path):
    _study(tmp_path, "f")
    _fifo(tmp_path / "f")
    code, _, stderr = run_subprocess(["reproduce", "s.toml", "--out", "out"], tmp_path,
                                     timeout=HANG_GUARD_S)
    assert_refused(code, stderr, {"s.toml", "f"}, tmp_path, "a FIFO")
    assert "deployment file" in stderr


@pytest.mark.parametrize("kind", ["fifo", "directory"])
def test_a_study_file_that_is_not_a_regular_file_is_refused(tmp_path, kind):
    path = tmp_path / "s.toml"
    _fifo(path) if kind == "fifo" else path.mkdir()
    code, _, stderr = run_subprocess(["reproduce", "s.toml", "--out", "out"], tmp_path,
                                     timeout=HANG_GUARD_S)
    assert_refused(code, stderr, {"s.toml"}, tmp_path,
                   "a FIFO" if kind == "fifo" else "a directory")


def test_a_missing_study_deployment_says_it_cannot_be_read(tmp_path):
    _study(tmp_path, "nope.txt")
    code, _, stderr = run_in_process(["reproduce", "s.toml", "--out", "out"], tmp_path)
    assert_refused(code, stderr, {"s.toml"}, tmp_path, "cannot read deployment file")
    assert "nope.txt: no such file" in stderr and "cannot write" not in stderr


def _bytes_read() -> int:
    """Bytes this process has read so far (``rchar`` of /proc/self/io): work, not time."""
    for line in Path("/proc/self/io").read_text().splitlines():
        if line.startswith("rchar:"):
            return int(line.split()[1])
    raise AssertionError("no rchar in /proc/self/io")


def test_an_oversize_geojson_deployment_is_refused_unread(tmp_path):
    big = tmp_path / "d.geojson"
    with open(big, "wb") as fh:  # sparse: 100 MB on paper, nothing on disk
        fh.truncate(100 * 10**6)
    read_before = _bytes_read()
    code, _, stderr = run_in_process(["run", "--quiet", "--deployment", "d.geojson",
                                      "--origin", "52.2,0.12"], tmp_path)
    assert _bytes_read() - read_before < 10**7  # unread: not the 100 MB, not the 64 MiB cap
    assert_refused(code, stderr, {"d.geojson"}, tmp_path, "100000000 bytes")
    assert "67108864" in stderr and "MAX_INPUT_BYTES" in stderr


def test_read_input_refuses_what_grows_past_the_cap(tmp_path, monkeypatch):
    import sedmag.core.inputs as inputs

    f = tmp_path / "x"
    f.write_bytes(b"x" * 100)
    with pytest.raises(InputError, match="at most 10 bytes"):
        read_input(f, max_bytes=10)
    real_stat = os.stat
    monkeypatch.setattr(inputs.os, "stat", lambda p, *a, **k: os.stat_result(
        (stat.S_IFREG | 0o644, 0, 0, 1, 0, 0, 5, 0, 0, 0)) if str(p) == str(f)
        else real_stat(p, *a, **k))
    with pytest.raises(InputError, match="grew while read"):
        read_input(f, max_bytes=10)


# --- outputs that are not regular files ----------------------------------------------

@pytest.mark.parametrize("kind", ["fifo", "directory", "socket"])
def test_an_output_that_is_not_a_regular_file_is_refused(tmp_path, kind):
    path = tmp_path / "m.json"
    held = None
    if kind == "fifo":
        _fifo(path)
    elif kind == "directory":
        path.mkdir()
    else:
        held = _socket(path)
    try:
        code, _, stderr = run_in_process(["run", "--quiet", *SMALL, "--json", "m.json"],
                                         tmp_path)
        mode = os.lstat(path).st_mode
    finally:
        if held is not None:
            held.close()
    assert_refused(code, stderr, {"m.json"}, tmp_path,
                   "is a directory" if kind == "directory" else "not a regular file")
    assert {"fifo": stat.S_ISFIFO, "directory": stat.S_ISDIR,
            "socket": stat.S_ISSOCK}[kind](mode), "the output path was replaced"


@pytest.mark.skipif(os.geteuid() == 0, reason="as root a regression would replace the "
                    "system's /dev/null; the private device node below covers root")
def test_dev_null_as_an_output_is_refused(tmp_path):
    code, _, stderr = run_in_process(["run", "--quiet", *SMALL, "--json", "/dev/null"],
                                     tmp_path)
    assert_refused(code, stderr, set(), tmp_path, "a character device, not a regular file")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_device_node_as_an_output_is_refused(tmp_path):
    try:
        os.mknod(tmp_path / "null", stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except (PermissionError, OSError):
        pytest.skip("mknod of a device needs privileges")
    code, _, stderr = run_in_process(["run", "--quiet", *SMALL, "--json", "null"], tmp_path)
    assert_refused(code, stderr, {"null"}, tmp_path, "a character device")
    assert stat.S_ISCHR(os.lstat(tmp_path / "null").st_mode)


def test_a_symlink_to_a_fifo_is_refused_as_an_output(tmp_path):
    _fifo(tmp_path / "pipe")
    os.symlink("pipe", tmp_path / "m.json")
    code, _, stderr = run_in_process(["run", "--quiet", *SMALL, "--json", "m.json"], tmp_path)
    assert_refused(code, stderr, {"pipe", "m.json"}, tmp_path, "a FIFO")
    assert os.path.islink(tmp_path / "m.json")


def test_commit_files_refuses_a_fifo_target(tmp_path):
    _fifo(tmp_path / "p")
    with pytest.raises(OutputError, match="FIFO"):
        commit_files([(tmp_path / "p", "x")])
    assert stat.S_ISFIFO(os.lstat(tmp_path / "p").st_mode)


def test_a_symlink_output_is_written_through_to_its_target(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "m.json").write_text("old")
    os.symlink("data/m.json", tmp_path / "m.json")
    os.symlink("data/new.csv", tmp_path / "t.csv")  # dangling: the target is created
    code, _, stderr = run_in_process(["run", "--quiet", *SMALL, "--json", "m.json",
                                      "--trace", "t.csv"], tmp_path)
    assert code == 0, stderr
    assert os.path.islink(tmp_path / "m.json") and os.path.islink(tmp_path / "t.csv")
    assert json.loads((tmp_path / "data" / "m.json").read_text())["planner"] == "zcurve"
    assert (tmp_path / "data" / "new.csv").read_text().startswith("drone,")
    assert sorted(os.listdir(tmp_path / "data")) == ["m.json", "new.csv"]  # no staging left


# --- a full disk names the file --------------------------------------------------------

@pytest.mark.parametrize("fails", ["content", "manifest"])
def test_a_full_disk_names_the_output_file(tmp_path, monkeypatch, fails):
    import sedmag.io.commit as commit

    real = commit._write

    def full(path, content, mode):
        if (fails == "manifest") == ("MANIFEST" in Path(path).name):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # no file name, as write()
        real(path, content, mode)

    monkeypatch.setattr(commit, "_write", full)
    (tmp_path / "out").mkdir()
    code, _, stderr = run_in_process(["run", "--quiet", *SMALL, "--json", "out/x.json"],
                                     tmp_path)
    assert_refused(code, stderr, {"out"}, tmp_path,
                   "cannot write out/x.json: No space left on device")
    assert os.listdir(tmp_path / "out") == []
    assert not any(n.startswith(STAGING_PREFIX) for n in os.listdir(tmp_path / "out"))


# --- study names ---------------------------------------------------------------------

@pytest.mark.parametrize("name", ["../escaped", "ABSOLUTE", "", ".", "a/b", ".hidden"])
def test_a_study_name_that_is_not_a_plain_name_is_refused(tmp_path, name):
    (tmp_path / "work").mkdir()
    work = tmp_path / "work"
    if name == "ABSOLUTE":  # an absolute path, inside tmp_path so a regression stays there
        name = str(tmp_path / "absolute")
    (work / "d.txt").write_bytes(DEPLOYMENT)
    _study(work, "d.txt", name=name)
    code, _, stderr = run_in_process(["reproduce", "s.toml"], work)
    assert_refused(code, stderr, {"s.toml", "d.txt"}, work, "must be a plain name")
    assert os.listdir(tmp_path) == ["work"]


def test_a_study_region_of_booleans_is_refused(tmp_path):
    (tmp_path / "s.toml").write_text(
        '[study]\nname = "s"\nseeds = 1\n[scenario]\nsensors = 10\n'
        'region = [[true, false], [30, 0], [30, 30]]\n[[series]]\nplanner = "zcurve"\n')
    code, _, stderr = run_in_process(["reproduce", "s.toml", "--out", "out"], tmp_path)
    assert_refused(code, stderr, {"s.toml"}, tmp_path, "true/false are not numbers")


def test_a_study_report_that_is_a_fifo_is_refused_before_any_mission(tmp_path):
    (tmp_path / "d.txt").write_bytes(DEPLOYMENT)
    _study(tmp_path, "d.txt")
    (tmp_path / "out").mkdir()
    _fifo(tmp_path / "out" / "report.md")
    code, _, stderr = run_in_process(["reproduce", "s.toml", "--out", "out"], tmp_path)
    assert_refused(code, stderr, {"s.toml", "d.txt", "out"}, tmp_path, "a FIFO")
    assert os.listdir(tmp_path / "out") == ["report.md"]  # no store was made


def test_a_shipped_study_resolves_beside_its_own_output_directory(tmp_path, monkeypatch):
    from sedmag.study.files import study_path

    monkeypatch.chdir(tmp_path)
    (tmp_path / "quick").mkdir()  # what a first `sedmag reproduce quick` leaves
    assert study_path("quick").name == "quick.toml"
