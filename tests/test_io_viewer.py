"""The interactive HTML viewer: its content (fast, in Python) and, in headless Chromium,
that the page loads offline, draws something, and logs no console error."""

import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from sedmag import Scenario, get_planner, run_mission
from sedmag.field.frame import LocalFrame
from sedmag.io.viewer import flight_times_s, viewer_figure, viewer_html

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None,
    reason="headless Chromium not found, so the HTML viewer was not tested in a "
           "browser (Debian: apt-get install chromium; .ci/run installs it)")

#: Injected at the top of <head> of a copy of the page: records uncaught errors and
#: console.error calls, then (after load) writes what it saw into the DOM.
PROBE = """<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push('error: ' + e.message));
const _ce = console.error;
console.error = (...a) => { window.__errors.push('console.error: ' + a.join(' ')); _ce(...a); };
window.addEventListener('load', () => setTimeout(() => {
  const gd = document.getElementById('sedmag-mission');
  const p = document.createElement('pre'); p.id = 'probe';
  p.textContent = JSON.stringify({errors: window.__errors,
    plotly: typeof Plotly, traces: gd && gd.data ? gd.data.length : -1,
    svg: document.querySelectorAll('.main-svg').length,
    points: document.querySelectorAll('.scatterlayer .point').length,
    slider: document.querySelectorAll('.slider-container').length});
  document.body.appendChild(p);
}, 1000));
</script>"""


@pytest.fixture(scope="module")
def two_drones():
    return run_mission(Scenario(sensors=80, drones=2), get_planner("zcurve"), seed=2)


@pytest.fixture(scope="module")
def one_drone():
    return run_mission(Scenario(sensors=60, region=((0.0, 0.0), (60.0, 0.0), (60.0, 60.0),
                                                    (0.0, 60.0))),
                       get_planner("ssedmag"), seed=1)


def test_figure_shows_everything_the_issue_lists(two_drones):
    fig = viewer_figure(two_drones, frame=LocalFrame(52.2053, 0.1218))
    names = [t.name for t in fig.data]
    for name in ("region", "sectors", "error", "sensor (true)", "estimate", "drone 0 path",
                 "drone 1 path", "drone 0 beacon points", "drone 1 beacon points",
                 "drone 0 start", "drone 1 end", "drone now (play)"):
        assert name in names, name
    timed = next(t for t in fig.data if t.name == "drone 0 time")
    assert np.all(np.diff(np.asarray(timed.marker.color)) >= 0)  # coloured by time
    beacons = sum(len(t.x) for t in fig.data if t.name.endswith("beacon points"))
    assert beacons == two_drones.beacon_points
    sensors = next(t for t in fig.data if t.name == "sensor (true)")
    assert all("error" in s and "beacons heard" in s and "lat" in s for s in sensors.text)
    assert len(fig.frames) >= 2 and fig.layout.sliders[0].steps
    assert fig.layout.updatemenus[0].buttons[0].label == "play"


def test_flight_times_follow_the_latency_model(one_drone):
    rows = [(r.x, r.y, r.event, r.target) for r in one_drone.trace]
    t = flight_times_s(rows, 2.0, 0.00064)
    assert t[-1] == pytest.approx(one_drone.latency_s, rel=1e-9)


def test_page_is_self_contained(one_drone):
    html = viewer_html(one_drone)
    assert len(html) > 3_000_000  # plotly.js is embedded
    assert not re.findall(r"<script[^>]+src=", html)  # nothing fetched
    assert html == viewer_html(one_drone)  # same mission, same bytes


def _chromium(args, tmp_path):
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           f"--user-data-dir={tmp_path / 'profile'}",
           "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9",  # offline
           "--enable-logging=stderr", "--v=0", "--virtual-time-budget=15000",
           "--window-size=1400,900", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180)


def _probe(html, tmp_path):
    page = tmp_path / "probe.html"
    page.write_text(html.replace("<head>", "<head>" + PROBE, 1))
    proc = _chromium(["--dump-dom", page.as_uri()], tmp_path)
    found = re.search(r'<pre id="probe">(.*?)</pre>', proc.stdout, flags=re.S)
    assert found, proc.stderr[-2000:]
    text = found.group(1).replace("&quot;", '"').replace("&amp;", "&")
    return json.loads(text), proc.stderr


def _console_errors(stderr):
    return [line for line in stderr.splitlines()
            if "CONSOLE" in line and ("ERROR" in line or "Uncaught" in line)]


@needs_chromium
def test_viewer_loads_offline_in_headless_chromium(two_drones, tmp_path):
    html = viewer_html(two_drones, frame=LocalFrame(52.2053, 0.1218))
    seen, stderr = _probe(html, tmp_path)
    assert seen["errors"] == [] and not _console_errors(stderr), (seen, _console_errors(stderr))
    assert seen["plotly"] == "object"
    assert seen["traces"] == len(viewer_figure(two_drones).data)
    assert seen["svg"] >= 1 and seen["slider"] == 1
    assert seen["points"] > two_drones.sensors  # the markers were drawn

    page = tmp_path / "viewer.html"
    page.write_text(html)
    shot = tmp_path / "shot.png"
    proc = _chromium([f"--screenshot={shot}", page.as_uri()], tmp_path)
    assert shot.exists(), proc.stderr[-2000:]
    assert not _console_errors(proc.stderr)
    import matplotlib.image

    img = matplotlib.image.imread(shot)[..., :3]
    colours = np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert img.std() > 0.05 and len(colours) > 100  # not a blank page


@needs_chromium
def test_the_probe_catches_a_broken_page(tmp_path):
    """The browser check can fail: a page whose script throws is reported."""
    seen, stderr = _probe("<html><head></head><body><div id='sedmag-mission'></div>"
                          "<script>undefinedFunction()</script></body></html>", tmp_path)
    assert seen["errors"] and seen["plotly"] == "undefined"
    assert _console_errors(stderr)


def test_beacon_points_lie_small_and_translucent_under_the_sensors(two_drones):
    fig = viewer_figure(two_drones)
    names = [t.name for t in fig.data]
    beacon = [k for k, n in enumerate(names) if n.endswith("beacon points")]
    sensors = names.index("sensor (true)")
    assert beacon and max(beacon) < sensors  # drawn first: under the sensors
    for k in beacon:
        assert fig.data[k].opacity < 0.5 and fig.data[k].marker.size <= 5
    toggle = fig.layout.updatemenus[-1]
    show, hide = toggle.buttons
    assert show.args == ({"visible": True}, tuple(beacon))
    assert hide.args == ({"visible": False}, tuple(beacon))
