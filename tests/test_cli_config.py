"""Radio and flight settings from the command line, the radio presets, ``--config FILE.toml``
and ``--print-config`` (issue 21, item 1)."""

import json
import math
import tomllib

import pytest

from sedmag.cli import main
from sedmag.core.config import RADIO_PRESETS, RadioConfig, radio_preset
from sedmag.core.errors import ConfigError

SMALL = ["--sensors", "40", "--region-size", "50", "--seed", "4", "--quiet"]


def metrics(tmp_path, *args, name="m.json"):
    path = tmp_path / name
    main(["run", *SMALL, *args, "--json", str(path)])
    m = json.loads(path.read_text())
    return {k: v for k, v in m.items() if not k.endswith("_time_s")}


def test_presets_give_the_documented_ranges():
    assert radio_preset("paper") == RadioConfig()
    assert RadioConfig().sensor_range_m == pytest.approx(8 * 10 ** (6.5 / 33))  # 12.59 m
    cc = radio_preset("cc2420-0dbm")
    assert (cc.tx_power_dbm, cc.sensitivity_dbm) == (0.0, -90.0)
    assert cc.sensor_range_m == pytest.approx(8 * 10 ** ((90 - 58.5) / 33))  # 72.05 m
    assert radio_preset("cc2420-0dbm", exponent=2.5, tx_power_dbm=None).exponent == 2.5
    assert radio_preset("cc2420-0dbm", tx_power_dbm=None).tx_power_dbm == 0.0
    with pytest.raises(ConfigError, match="unknown"):
        radio_preset("wifi")
    assert set(RADIO_PRESETS) == {"paper", "cc2420-0dbm"}


def test_radio_and_speed_options_reach_the_scenario(tmp_path):
    m = metrics(tmp_path, "--tx-power", "-10", "--sensitivity", "-92",
                "--path-loss-exponent", "3.0", "--speed", "5", "--altitude", "3")
    sc = m["scenario"]
    assert sc["sensor_range_m"] == pytest.approx(8 * 10 ** ((-10 + 92 - 58.5) / 30))
    assert sc["speed_mps"] == 5.0 and sc["altitude_m"] == 3.0
    base = metrics(tmp_path, "--speed", "2", name="b.json")
    fast = metrics(tmp_path, "--speed", "4", name="f.json")
    assert fast["path_length_m"] == base["path_length_m"]
    for m, speed in ((base, 2.0), (fast, 4.0)):  # latency = L / v + N_B t_b (eq. 2-3)
        airtime = m["beacon_points"] * m["scenario"]["beacon_airtime_s"]
        assert m["latency_s"] == pytest.approx(m["path_length_m"] / speed + airtime, rel=1e-9)


def test_altitude_above_the_paper_range_needs_more_power(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", *SMALL, "--altitude", "20"])
    assert exc.value.code == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "12.59 m" in err
    m = metrics(tmp_path, "--radio-preset", "cc2420-0dbm", "--altitude", "20",
                "--region-size", "200")
    assert m["scenario"]["altitude_m"] == 20.0
    assert m["scenario"]["sensor_range_m"] == pytest.approx(72.05, abs=0.01)


def test_print_config_round_trips_to_the_same_mission(tmp_path, capsys):
    args = ["--planner", "ssedmag", "--radio-preset", "cc2420-0dbm", "--altitude", "15",
            "--region-size", "150", "--tx-power", "-5", "--speed", "3", "--sigma", "2.5",
            "-o", "sweep_rounds=1"]
    capsys.readouterr()
    main(["run", *SMALL, *args, "--print-config"])
    text = capsys.readouterr().out
    data = tomllib.loads(text)
    assert data["tx-power"] == -5.0 and data["radio-preset"] == "cc2420-0dbm"
    assert data["option"] == ["sweep_rounds=1"] and data["sigma"] == 2.5
    assert "json" not in data and "print-config" not in data and "config" not in data
    config = tmp_path / "c.toml"
    config.write_text(text)
    direct = metrics(tmp_path, *args, name="direct.json")
    path = tmp_path / "via.json"
    main(["run", "--config", str(config), "--json", str(path)])
    via = {k: v for k, v in json.loads(path.read_text()).items() if not k.endswith("_time_s")}
    assert via == direct


def test_flags_override_the_config_file(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text('sensors = 40\nregion-size = 50.0\nseed = 4\nquiet = true\n'
                      'sigma = 1.0\nspeed = 1.0\n')
    path = tmp_path / "m.json"
    main(["run", "--config", str(config), "--speed", "4", "--json", str(path)])
    sc = json.loads(path.read_text())["scenario"]
    assert sc["speed_mps"] == 4.0 and sc["sigma_db"] == 1.0


def test_print_config_leaves_out_what_a_deployment_file_fixes(tmp_path, capsys, intel_lab):
    capsys.readouterr()
    main(["run", "--deployment", str(intel_lab), "--print-config"])
    data = tomllib.loads(capsys.readouterr().out)
    assert "sensors" not in data and "layout" not in data
    assert data["deployment"] == str(intel_lab)


@pytest.mark.parametrize(("text", "needle"), [
    ("tx_power = 0\n", "did you mean 'tx-power'"),
    ("nonsense = 1\n", "unknown option 'nonsense'"),
    ("option = \"a=1\"\n", "give a list"),
    ("sensors = [1, 2]\n", "not a list"),
    ("quiet = 1\n", "true or false"),
    ("[sensors]\nx = 1\n", "not a table"),
    ("sensors = \n", "not valid TOML"),
    ("drones = \"many\"\n", "drones"),
    ("altitude = -3.0\n", "altitude"),
    ("a = " + "[" * 100_000 + "]" * 100_000 + "\n", "nested too deep"),
    ("drones = " + "9" * 5000 + "\n", "not a usable TOML file"),
])
def test_a_bad_config_file_is_one_line(tmp_path, capsys, text, needle):
    config = tmp_path / "c.toml"
    config.write_text(text)
    out = tmp_path / "m.json"
    with pytest.raises(SystemExit) as exc:
        main(["run", *SMALL, "--config", str(config), "--json", str(out)])
    assert exc.value.code in (1, 2)
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("sedmag: error:") and needle in err
    assert not out.exists()


def test_config_file_must_be_a_readable_utf8_file(tmp_path, capsys):
    for path, needle in ((tmp_path / "none.toml", "no such file"),
                         (tmp_path, "not a regular file")):
        with pytest.raises(SystemExit):
            main(["run", "--config", str(path)])
        assert needle in capsys.readouterr().err
    utf16 = tmp_path / "u.toml"
    utf16.write_bytes("sensors = 40\n".encode("utf-16"))
    with pytest.raises(SystemExit):
        main(["run", "--config", str(utf16)])
    assert "UTF-16" in capsys.readouterr().err


def test_the_config_file_is_not_also_an_output(tmp_path, capsys):
    config = tmp_path / "c.toml"
    config.write_text("sensors = 40\n")
    with pytest.raises(SystemExit) as exc:
        main(["run", "--config", str(config), "--json", str(config)])
    assert exc.value.code == 2
    assert config.read_text() == "sensors = 40\n"
    capsys.readouterr()


def test_the_radio_changes_the_mission(tmp_path):
    paper = metrics(tmp_path, name="p.json")
    louder = metrics(tmp_path, "--tx-power", "-15", name="l.json")
    assert louder["scenario"]["sensor_range_m"] > paper["scenario"]["sensor_range_m"]
    assert louder["path_length_m"] != paper["path_length_m"]
    assert math.isfinite(louder["rmse_m"])


def test_the_metrics_table_prints_the_range_and_the_altitude(capsys):
    main(["run", "--sensors", "40", "--region-size", "150", "--seed", "4",
          "--radio-preset", "cc2420-0dbm", "--altitude", "20"])
    out = capsys.readouterr().out
    assert "scenario.sensor_range_m" in out and "72.05" in out
    assert "scenario.altitude_m" in out


def test_the_metrics_table_summarizes_per_drone_lists(capsys):
    main(["run", "--planner", "ssedmag", "--drones", "3", "--sensors", "80", "--seed", "0"])
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("planner_info.drones"))
    assert line.split(None, 1)[1] == "3 entries (in full in --json)"
    assert max(len(ln) for ln in out.splitlines()) < 150
