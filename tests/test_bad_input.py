"""Every bad input of issue 11, refused cleanly: one line naming the input, non-zero exit,
no traceback, no output file. Each case is a named regression test; the fuzz suite
(test_fuzz_inputs.py) generalizes them."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from contract import HANG_GUARD_S, assert_refused, run_in_process, run_subprocess
from sedmag import (
    ConfigError,
    DroneConfig,
    LocalizationConfig,
    PlannerError,
    RadioConfig,
    Scenario,
    SedmagError,
    get_planner,
    run_mission,
)
from sedmag.core.errors import ConfigTypeError, DeploymentError
from sedmag.core.validation import Interval, OneOf
from sedmag.planners import PLANNERS, planner_names, planner_options

SMALL = ["--sensors", "20", "--region-size", "30"]

#: (name, extra files to create, arguments, text the one error line must contain)
RUN_CASES = [
    ("id_too_large_for_int64", {"d.txt": b"9223372036854775808 0 0\n1 1 1\n"},
     ["--deployment", "d.txt"], "does not fit a 64-bit integer"),
    ("binary_deployment", {"d.txt": bytes(range(256)) * 4}, ["--deployment", "d.txt"],
     "binary file"),
    ("utf16_deployment", {"d.txt": "id x y\n1 0 0\n2 1 1\n".encode("utf-16")},
     ["--deployment", "d.txt"], "UTF-16"),
    ("latin1_deployment", {"d.txt": "# caf\xe9\n1 0 0\n".encode("latin-1")},
     ["--deployment", "d.txt"], "not UTF-8"),
    ("underscore_number", {"d.txt": b"1_0 0 0\n2 1 1\n"}, ["--deployment", "d.txt"],
     "expected 'id x y'"),
    ("inf_coordinate", {"d.txt": b"1 inf 0\n2 1 1\n"}, ["--deployment", "d.txt"],
     "expected 'id x y'"),
    ("huge_coordinate", {"d.txt": b"1 1e300 0\n2 1 1\n"}, ["--deployment", "d.txt"],
     "within +-1e+07 m"),
    ("negative_seed", {}, ["--seed", "-1", *SMALL], "'--seed'"),
    ("density_inf", {}, ["--density", "inf"], "density_per_m2=inf"),
    ("density_huge", {}, ["--density", "1e6"], "at most 1000000 are supported"),
    ("region_1e300", {}, ["--region", "0,0 1e300,0 1e300,1e300 0,1e300"], "--region"),
    ("region_nan", {}, ["--region", "0,0 nan,0 1,1"], "--region"),
    ("region_size_inf", {}, ["--region-size", "inf"], "--region-size"),
    ("option_name", {}, ["-o", "name=fake", *SMALL], "has no option 'name'"),
    ("unknown_option_lists_valid", {}, ["-o", "fake=1", *SMALL],
     "valid options: exact_max_expansions, exact_time_limit_s, order_method"),
    ("option_twice", {}, ["-o", "sweep_rounds=1", "-o", "sweep_rounds=2", *SMALL],
     "given twice"),
    ("sweep_rounds_abc", {}, ["-o", "sweep_rounds=abc", *SMALL], "sweep_rounds='abc'"),
    ("sweep_rounds_1e9", {}, ["-o", "sweep_rounds=1e9", *SMALL], "sweep_rounds="),
    ("sweep_rounds_big_int", {}, ["-o", "sweep_rounds=1000000000", *SMALL], "sweep_rounds="),
    ("sweep_rounds_negative", {}, ["-o", "sweep_rounds=-1", *SMALL], "sweep_rounds=-1"),
    ("sweep_radius_zero", {}, ["-o", "sweep_radius_m=0", *SMALL], "sweep_radius_m=0"),
    ("reuse_tol_negative", {}, ["-o", "reuse_tol_m=-1", *SMALL], "reuse_tol_m=-1"),
    ("trust_range_negative", {}, ["--planner", "ssedmag", "-o", "trust_range_factor=-1",
                                  *SMALL], "trust_range_factor=-1"),
    ("merge_m_abc", {}, ["--planner", "ssedmag", "-o", "merge_m=abc", *SMALL], "merge_m='abc'"),
    ("time_limit_nan", {}, ["-o", "exact_time_limit_s=NaN", *SMALL], "exact_time_limit_s"),
    ("order_method_unknown", {}, ["-o", "order_method=best", *SMALL], "order_method='best'"),
    ("json_and_trace_same_file", {}, ["--json", "X", "--trace", "X", *SMALL],
     "--json and --trace name the same file"),
    ("json_and_plot_same_file", {}, ["--json", "X.png", "--plot", "X.png", *SMALL],
     "--json and --plot name the same file"),
    ("output_overwrites_input", {"d.txt": b"1 0 0\n2 1 1\n"},
     ["--deployment", "d.txt", "--json", "d.txt"], "is the --deployment input"),
    ("plot_not_png", {}, ["--plot", "out.txt", *SMALL], "must end in .png"),
    ("sigma_1e9", {}, ["--sigma", "1e9", *SMALL], "sigma_db="),
    ("sigma_1e3", {}, ["--sigma", "1e3", *SMALL], "sigma_db="),
    ("sensors_and_density", {}, ["--sensors", "80", "--density", "0.01"],
     "give --sensors or --density, not both"),
    ("sensors_and_deployment", {"d.txt": b"1 0 0\n2 1 1\n"},
     ["--sensors", "80", "--deployment", "d.txt"], "--sensors has no effect"),
    ("altitude_72", {}, ["--altitude", "72", *SMALL], "altitude_m=72"),
    ("altitude_1000", {}, ["--altitude", "1000", *SMALL], "altitude_m=1000"),
    ("altitude_nan", {}, ["--altitude", "nan", *SMALL], "altitude_m=nan"),
    ("min_beacons_huge", {}, ["--min-beacons", "100000", *SMALL], "min_beacons="),
    ("drones_huge", {}, ["--drones", "1000000", *SMALL], "drones="),
    ("sensors_huge", {}, ["--sensors", "10000000"], "sensors=10000000"),
    ("drones_times_sensors", {}, ["--sensors", "1000000", "--region-size", "4564",
                                  "--layout", "uniform", "--drones", "101"],
     "drone-sensor pairs"),
    ("dense_field_exhausts_memory", {}, ["--sensors", "30000", "--region-size", "100"],
     "neighbour links (mean degree"),
    ("deployment_is_a_device", {}, ["--deployment", "/dev/zero"], "not a regular file"),
    ("deployment_is_a_directory", {}, ["--deployment", "."], "--deployment"),
]


@pytest.mark.parametrize("files, args, message", [c[1:] for c in RUN_CASES],
                         ids=[c[0] for c in RUN_CASES])
def test_bad_run_input_is_refused_in_one_line(tmp_path, files, args, message):
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    before = set(os.listdir(tmp_path))
    code, _, stderr = run_in_process(["run", "--quiet", *args], tmp_path)
    assert_refused(code, stderr, before, tmp_path, message)


#: Inputs that used to hang (or fork thousands of processes): run as children with a
#: timeout, since an in-process runner cannot catch a hang.
HANG_CASES = [
    ("grown_field_in_huge_region", ["run", "--quiet", "--sensors", "60", "--region-size",
                                    "1e6"], "grown layout"),
    ("scan_resolution_1mm", ["run", "--quiet", "--planner", "scan", "-o",
                             "resolution_m=0.001", *SMALL], "resolution_m=0.001"),
    ("zcurve_resolution_1mm", ["run", "--quiet", "--planner", "zcurve", "-o",
                               "resolution_m=0.001", *SMALL], "resolution_m=0.001"),
    ("sweep_too_many_missions", ["sweep", "--quiet", "--seeds", "100000000"],
     "at most 100000"),
]


@pytest.mark.parametrize("args, message", [c[1:] for c in HANG_CASES],
                         ids=[c[0] for c in HANG_CASES])
def test_inputs_that_hung_are_refused_quickly(tmp_path, args, message):
    code, _, stderr = run_subprocess(args, tmp_path, timeout=HANG_GUARD_S)
    assert_refused(code, stderr, set(), tmp_path, message)


def test_sweep_workers_are_capped_at_the_cores(tmp_path):
    code, _, stderr = run_subprocess(["sweep", "--quiet", "--sensors", "15", "--seeds", "1",
                                      "--workers", "100000"], tmp_path, timeout=HANG_GUARD_S)
    assert code == 0, stderr
    assert stderr.splitlines() == [
        f"sedmag: note: --workers 100000 capped at {len(os.sched_getaffinity(0))}, "
        f"the CPU cores available"]


SWEEP_CASES = [
    ("negative_first_seed", ["--first-seed", "-1"], "'--first-seed'"),
    ("zero_seeds", ["--seeds", "0"], "--seeds 0"),
    ("zero_workers", ["--workers", "0"], "--workers 0"),
    ("rows_and_figure_same_file", ["--rows", "X.png", "--figure", "X.png"],
     "--rows and --figure name the same file"),
    ("rows_and_figure_same_name_as_issue", ["--rows", "X", "--figure", "X"], "--figure X"),
    ("figure_not_png", ["--figure", "X.txt"], "must end in .png"),
    ("unknown_planner", ["--planner", "nope"], "unknown planner 'nope'"),
    ("sensors_huge", ["--sensors", "10000000"], "sensors=10000000"),
    ("sigma_nan", ["--sigma", "nan"], "sigma_db=nan"),
]


@pytest.mark.parametrize("args, message", [c[1:] for c in SWEEP_CASES],
                         ids=[c[0] for c in SWEEP_CASES])
def test_bad_sweep_input_is_refused_in_one_line(tmp_path, args, message):
    code, _, stderr = run_in_process(["sweep", "--quiet", *args], tmp_path)
    assert_refused(code, stderr, set(), tmp_path, message)


# --- decisions on inputs that were accepted but suspect (docs/inputs.md) ---------------


def test_byte_order_mark_is_ignored_with_or_without_header(tmp_path):
    rows = "1 0 0\n2 5 0\n3 0 5\n"
    for name, text in (("plain.txt", rows), ("bom.txt", "\ufeff" + rows),
                       ("bom-header.txt", "\ufeffid,x,y\n" + rows)):
        (tmp_path / name).write_text(text, encoding="utf-8")
        code, stdout, stderr = run_in_process(["run", "--deployment", name], tmp_path)
        assert code == 0, stderr
        assert "sensors" in stdout


def test_exponent_numbers_are_still_read(tmp_path):
    (tmp_path / "d.txt").write_text("1 0 0\n2 5e0 0\n3 0 .5E1\n4 +1.5 -0.0\n")
    code, _, stderr = run_in_process(["run", "--quiet", "--deployment", "d.txt"], tmp_path)
    assert code == 0, stderr


# --- the Python API: the package's own errors, the same messages ------------------------


@pytest.mark.parametrize("kwargs, kind, message", [
    ({"sensors": "abc"}, ConfigTypeError, "sensors='abc': must be an integer"),
    ({"sensors": 2.5}, ConfigTypeError, "sensors=2.5: must be an integer"),
    ({"sensors": True}, ConfigTypeError, "sensors=True"),
    ({"sensors": 0}, ConfigError, "sensors=0"),
    ({"density_per_m2": math.inf}, ConfigError, "density_per_m2=inf"),
    ({"layout": "grid"}, ConfigError, "layout='grid': must be one of"),
    ({"region": "0,0 1,0 1,1"}, ConfigTypeError, "region="),
    ({"region": ((0, 0), (1, 0), (math.nan, 1))}, ConfigError, "finite"),
    ({"radio": None}, ConfigTypeError, "radio=None"),
    ({"drone": DroneConfig(altitude_m=20.0)}, ConfigError, "altitude_m=20"),
])
def test_scenario_refuses_wrong_types_and_values(kwargs, kind, message):
    with pytest.raises(kind, match=None) as info:
        Scenario(**kwargs)
    assert message in str(info.value)
    assert isinstance(info.value, SedmagError)


@pytest.mark.parametrize("factory, kwargs, message", [
    (DroneConfig, {"speed_mps": math.inf}, "speed_mps=inf: must be a finite number"),
    (DroneConfig, {"speed_mps": 0}, "speed_mps=0"),
    (DroneConfig, {"altitude_m": "1"}, "altitude_m='1': must be a number"),
    (RadioConfig, {"sigma_db": -1}, "sigma_db=-1"),
    (RadioConfig, {"sigma_db": 1e9}, "sigma_db=1000000000.0: must be in [0, 20] dB"),
    (RadioConfig, {"two_slope": 1}, "two_slope=1: must be true or false"),
    (LocalizationConfig, {"min_beacons": 2}, "min_beacons=2"),
    (LocalizationConfig, {"min_beacons": 3.0}, "min_beacons=3.0: must be an integer"),
])
def test_sub_configurations_refuse_wrong_values(factory, kwargs, message):
    with pytest.raises(ConfigError) as info:
        factory(**kwargs)
    assert message in str(info.value)


def test_region_may_be_a_numpy_array():
    square = np.array([[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]])
    assert Scenario(sensors=5, region=square).region == ((0.0, 0.0), (20.0, 0.0),
                                                         (20.0, 20.0), (0.0, 20.0))


def test_oversized_deployment_file_is_refused_unread(tmp_path, monkeypatch):
    import sedmag.core.inputs
    import sedmag.field.files as files

    f = tmp_path / "d.txt"
    f.write_text("1 0 0\n2 1 1\n")
    monkeypatch.setattr(sedmag.core.inputs, "MAX_INPUT_BYTES", 10)
    with pytest.raises(DeploymentError, match="at most 10"):
        files.load_deployment(f, 12.59)


def test_deployment_file_with_too_many_links_is_refused(tmp_path, monkeypatch):
    import sedmag.field.deployment as dep
    from sedmag.field.files import load_deployment

    f = tmp_path / "d.txt"
    f.write_text("".join(f"{i} {i % 3} {i // 3}\n" for i in range(9)))
    monkeypatch.setattr(dep, "MAX_LINKS", 10)
    with pytest.raises(DeploymentError, match="36 neighbour links"):
        load_deployment(f, 12.59)


def test_type_errors_are_also_type_errors():
    with pytest.raises(TypeError):
        Scenario(sensors="abc")


@pytest.mark.parametrize("seed, message", [(-1, "seed=-1"), (None, "seed=None"),
                                           (1.5, "seed=1.5"), (True, "seed=True"),
                                           ("1", "seed='1'")])
def test_run_mission_refuses_bad_seeds(seed, message):
    with pytest.raises(ConfigError) as info:
        run_mission(Scenario(sensors=5), get_planner("sedmag"), seed=seed)
    assert message in str(info.value)


def test_numpy_integer_seed_is_accepted():
    scenario = Scenario(sensors=8, region=((0, 0), (20, 0), (20, 20), (0, 20)))
    a = run_mission(scenario, get_planner("zcurve"), seed=np.int64(3))
    assert a.seed == 3 and type(a.seed) is int


@pytest.mark.parametrize("planner, message", [
    (None, "planner=None"), ("sedmag", "get_planner('sedmag')"),
    (PLANNERS["sedmag"], "is a class"), (42, "planner=42")])
def test_run_mission_refuses_what_is_not_a_planner(planner, message):
    with pytest.raises(ConfigTypeError) as info:
        run_mission(Scenario(sensors=5), planner, seed=0)
    assert message in str(info.value)


def test_cli_and_api_give_the_same_message(tmp_path):
    with pytest.raises(ConfigError) as info:
        get_planner("sedmag", sweep_rounds=-1)
    code, _, stderr = run_in_process(["run", "-o", "sweep_rounds=-1"], tmp_path)
    assert stderr.strip() == f"sedmag: error: {info.value}"


@pytest.mark.parametrize("name", planner_names())
def test_every_planner_option_is_validated(name):
    """Each option of each planner refuses a value of a foreign type (a list)."""
    for option in planner_options(name):
        with pytest.raises(ConfigTypeError) as info:
            get_planner(name, **{option: [1]})
        assert f"planner {name!r}: {option}=[1]" in str(info.value)


@pytest.mark.parametrize("name", planner_names())
def test_every_numeric_planner_option_refuses_nan(name):
    defaults = PLANNERS[name]()
    for option in planner_options(name):
        value = getattr(defaults, option)
        if isinstance(value, float) or option.endswith(("_m", "_s", "_factor")):
            with pytest.raises(ConfigError, match=f"{option}=nan"):
                get_planner(name, **{option: math.nan})


def test_unknown_planner_name_lists_the_known_ones():
    with pytest.raises(PlannerError, match="choose one of: sedmag, ssedmag"):
        get_planner("nope")
    with pytest.raises(PlannerError):
        get_planner(None)  # type: ignore[arg-type]


def test_deployment_errors_are_deployment_errors(tmp_path):
    from sedmag.field.files import load_deployment

    bad = tmp_path / "d.txt"
    bad.write_bytes(b"\x00\x01")
    with pytest.raises(DeploymentError, match="binary"):
        load_deployment(bad, 12.59)


# --- the validation helper itself --------------------------------------------------------


def test_interval_ends_and_descriptions():
    assert Interval(0, 1).allows(0) and Interval(0, 1).allows(1)
    assert not Interval(0, 1, closed="right").allows(0)
    assert not Interval(0, 1, closed="left").allows(1)
    assert not Interval(0, None, closed="neither").allows(0)
    assert Interval(0, None, closed="neither", unit="m").describe() == "> 0 m"
    assert Interval(1, 1000).describe() == "in [1, 1000]"
    assert Interval(0, 100, closed="right").describe() == "in (0, 100]"
    assert OneOf(("a", "b")).describe() == "one of 'a', 'b'"


# --- the contract's other exits ----------------------------------------------------------


def test_a_bug_is_one_line_with_status_70(tmp_path, monkeypatch):
    import sedmag.world.mission

    def broken(*args, **kwargs):
        raise RuntimeError("boom\nsecond line")

    monkeypatch.setattr(sedmag.world.mission, "run_mission", broken)
    code, _, stderr = run_in_process(["run", "--json", "m.json"], tmp_path)
    assert code == 70
    assert stderr.splitlines() == ["sedmag: error: internal error: RuntimeError: boom second "
                                   "line (please report it; SEDMAG_TRACEBACK=1 shows the "
                                   "traceback)"]
    assert os.listdir(tmp_path) == []
    monkeypatch.setenv("SEDMAG_TRACEBACK", "1")
    with pytest.raises(RuntimeError):
        run_in_process(["run"], tmp_path)


def test_warnings_of_a_successful_run_are_one_line_each(tmp_path, monkeypatch):
    import warnings

    import sedmag.world.mission

    real = sedmag.world.mission.run_mission

    def warns(*args, **kwargs):
        for _ in range(3):
            warnings.warn("overflow\nin exp", RuntimeWarning, stacklevel=1)
        return real(*args, **kwargs)

    monkeypatch.setattr(sedmag.world.mission, "run_mission", warns)
    code, _, stderr = run_in_process(["run", "--quiet", *SMALL], tmp_path)
    assert code == 0
    assert stderr.splitlines() == ["sedmag: warning: overflow in exp"]
    (tmp_path / "apart.txt").write_text("1 0 0\n2 50 0\n")  # a field that is not connected
    code, _, stderr = run_in_process(["run", "--quiet", "--deployment",
                                      str(tmp_path / "apart.txt")], tmp_path)
    assert code == 1 and len(stderr.splitlines()) == 1  # on failure: the error alone
    assert "connected" in stderr


def test_a_note_does_not_precede_an_error(tmp_path):
    """Found by fuzzing: a capped worker count's note came before a later error."""
    code, _, stderr = run_in_process(["sweep", "--quiet", "--workers", "100000", "--drones",
                                      "0"], tmp_path)
    assert_refused(code, stderr, set(), tmp_path, "drones=0")
