"""`--web`: the WebPlot entity, the markers, the web service (MuJoCo's real web viewer, on loopback), and the
page in a real headless Chromium (skipped, saying so, where Debian's `chromium` is not installed)."""

import io
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError

ROOT = Path(__file__).resolve().parents[1]
KINEMATIC = """
new RobotSimu OpenHRP
new VectorConstant u
u.resize 38
plug u.out OpenHRP.control
new Dynamic dyn
plug OpenHRP.state dyn.position
"""


def _get(url: str, timeout: float = 20.0) -> bytes:
    with urllib.request.urlopen(url, timeout=timeout) as r:
        return r.read()


def _listening(port: int) -> list[str]:
    """The local addresses listening on `port` (from /proc/net/tcp and tcp6)."""
    found = []
    for name, width in (("tcp", 8), ("tcp6", 32)):
        path = Path("/proc/net") / name
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            parts = line.split()
            addr, hexport = parts[1].split(":")
            if parts[3] == "0A" and int(hexport, 16) == port:  # 0A: LISTEN
                raw = bytes.fromhex(addr)
                if width == 8:
                    found.append(socket.inet_ntop(socket.AF_INET, raw[::-1]))
                else:
                    words = b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))
                    found.append(socket.inet_ntop(socket.AF_INET6, words))
    return found


# -- WebPlot ---------------------------------------------------------------------------------------------------
@pytest.fixture
def kin():
    it = Interpreter(robot="talos")
    it.execute(KINEMATIC)
    return it


def test_webplot_samples_each_tick_and_writes_csv(kin, tmp_path):
    kin.execute("new WebPlot plots\nplots.add dyn.com com\nplots.add OpenHRP.state posture\nplots.every 2")
    u = np.zeros(38)
    u[0] = 0.2  # the base moves forward: the CoM with it
    kin.pool.entities["u"].out.publish(u, 0)
    kin.execute("OpenHRP.play 20")
    p = kin.pool.entities["plots"]
    assert p.count == 10  # every second tick
    count, rows = p.rows_since(0, 100)
    assert rows.shape == (10, 1 + 3 + 38)
    np.testing.assert_allclose(rows[:, 0], 0.005 * np.arange(2, 21, 2))
    assert np.all(np.diff(rows[:, 1]) > 0)  # com.x grows
    np.testing.assert_allclose(rows[-1, 1:4], kin.value("dyn.com"), atol=1e-12)
    out = tmp_path / "p.csv"
    assert "10 samples" in kin.execute(f"plots.csv {out}")
    lines = out.read_text().splitlines()
    assert lines[0].startswith("time,dyn.com.x,dyn.com.y,dyn.com.z,OpenHRP.state[0]")
    assert len(lines) == 11
    assert "com: dyn.com" in kin.execute("plots.list")


def test_webplot_ring_buffer_keeps_the_last_rows(kin):
    kin.execute("new WebPlot plots\nplots.capacity 10\nplots.add dyn.com\nOpenHRP.play 25")
    p = kin.pool.entities["plots"]
    count, rows = p.rows_since(0, 100)
    assert count == 25 and rows.shape[0] == 10
    np.testing.assert_allclose(rows[:, 0], 0.005 * np.arange(16, 26))
    count, rows = p.rows_since(22, 100)  # what a reader that has 22 rows gets
    assert rows.shape[0] == 3


def test_webplot_mistakes_get_located_messages(kin):
    kin.execute("new WebPlot plots\nplots.add dyn.com")
    for line, words in [("plots.add dyn.com", "already plots dyn.com"),
                        ("plots.add dyn.nothing", "nothing"),
                        ("plots.rm dyn.Jcom", "does not plot dyn.Jcom"),
                        ("plots.every 0", "0")]:
        with pytest.raises(SotError) as e:
            kin.execute(line, "w.sot")
        assert words in e.value.format() and "w.sot:1:" in e.value.format()
    kin.execute("new FeatureGeneric f")
    with pytest.raises(SotError) as e:
        kin.execute("plots.add f.error", "w.sot")
    assert "cannot be computed now" in e.value.format()


# -- markers ---------------------------------------------------------------------------------------------------
def test_convex_hull_of_two_soles():
    from sotshell.web.scene import convex_hull

    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [2, 0.5]])
    hull = convex_hull(pts)
    assert {tuple(p) for p in hull} == {(0, 0), (1, 0), (2, 0.5), (1, 1), (0, 1)}


def test_markers_of_the_standing_stack():
    """demos/stand.sot's graph on MuJoCo: both feet targets as frames, the CoM target, the CoM, the ZMP and
    the support polygon around both soles."""
    import mujoco

    from sotshell.web.scene import Scene

    it = Interpreter(robot="talos")
    text = (ROOT / "demos" / "stand.sot").read_text().replace("OpenHRP.play 2000", "OpenHRP.play 20")
    it.execute(text, "stand.sot")
    dev = it.pool.entities["OpenHRP"]
    scene = Scene(dev, dev.sim.mj)
    m = scene.frame(it.pool, it.pool.time)
    types = m["type"]
    caps = m[types == int(mujoco.mjtGeom.mjGEOM_CAPSULE)]
    assert len(caps) == 6  # two feet targets, three axes each
    feet = it.value("featureLfDes.position")[:3, 3]
    assert np.min(np.linalg.norm(caps["pos"] - feet - [0.08, 0, 0], axis=1)) < 1e-6  # the x axis of the left one
    spheres = m[types == int(mujoco.mjtGeom.mjGEOM_SPHERE)]
    com_target = it.value("featureComDes.errorIN")
    assert np.min(np.linalg.norm(spheres["pos"] - com_target, axis=1)) < 1e-9
    boxes = m[types == int(mujoco.mjtGeom.mjGEOM_BOX)]
    assert len(boxes) >= 4  # the polygon's edges
    xy = boxes["pos"][:, :2]
    left, right = it.value("dyn.lf")[:3, 3], it.value("dyn.rf")[:3, 3]
    assert xy[:, 1].max() > left[1] and xy[:, 1].min() < right[1]  # around both soles
    discs = m[types == int(mujoco.mjtGeom.mjGEOM_CYLINDER)]
    zmp = it.value("OpenHRP.zmp")
    assert np.min(np.linalg.norm(discs["pos"][:, :2] - zmp[:2], axis=1)) < 1e-9
    scene_model = scene.model
    assert scene_model is not dev.sim.model and scene_model.nq == dev.sim.model.nq  # the viewer's own copy


# -- the service: MuJoCo's web viewer behind the front page ---------------------------------------------------
@pytest.fixture
def served(kin):
    from sotshell.web.service import WebService

    warnings: list[str] = []
    service = WebService(kin.pool, "127.0.0.1", 0, warn=warnings.append)
    service.start()
    yield kin, service, warnings
    service.close()


def _wait(cond, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.1)
    return False


def test_service_shows_a_kinematic_robot_and_serves_the_plots(served):
    it, service, warnings = served
    it.execute("new WebPlot plots\nplots.add dyn.com com")
    u = np.zeros(38)
    u[0] = 0.1
    it.pool.entities["u"].out.publish(u, 0)
    base = service.url
    assert base.startswith("http://127.0.0.1:")
    # the kinematic robot's MuJoCo model is built off the control thread, then posed from its state
    assert _wait(lambda: (it.execute("OpenHRP.play 10"), service.status()["robot"] == "OpenHRP")[1])
    it.execute("OpenHRP.play 40")
    scene = service._scene
    # frames go at 30 Hz of wall time; once the ticks stop, the service's thread shows the last state
    assert _wait(lambda: np.allclose(scene.data.qpos[:3], it.value("OpenHRP.state")[:3], atol=1e-9), 10)
    status = json.loads(_get(base + "sot/status"))
    assert status["frames"] >= 1 and status["plots"]["plots"] >= 40 and status["failed"] is None
    data = json.loads(_get(base + "sot/data?layout=-1&since="))
    plot = data["plots"][0]
    assert plot["columns"][0] == ["com", "dyn.com.x"] and len(plot["rows"][0]) == 4
    again = json.loads(_get(base + f"sot/data?layout={data['layout']}&since={plot['count']}"))
    assert "columns" not in again["plots"][0] and again["plots"][0]["rows"] == []
    csv = _get(base + "sot/plots.csv").decode()
    assert csv.splitlines()[0] == "time,dyn.com.x,dyn.com.y,dyn.com.z"
    # the page: MuJoCo's viewer page with the panel; the viewer's files relayed through the same port
    page = _get(base).decode()
    assert '<script src="/sot/panel.js"></script>' in page and 'id="canvas"' in page
    import mujoco_studio_wasm

    js = _get(base + "web_client.js")
    assert js == (Path(mujoco_studio_wasm.DIST_DIR) / "web_client.js").read_bytes()
    # the robot's model (meshes: megabytes) replaces the viewer's empty one on the viewer's thread
    assert _wait(lambda: json.loads(_get(base + "model?total_bytes"))["total_bytes"] > 1e6)
    with pytest.raises(urllib.error.HTTPError) as e:  # no files dropped on a robot being watched
        _get(base + "drop")
    assert e.value.code == 403
    # both ports on loopback only
    assert _listening(service.port) == ["127.0.0.1"]
    assert _listening(service._front.upstream_port) == ["127.0.0.1"]
    assert warnings == []


def test_browser_disconnects_and_a_dead_viewer_do_not_stop_the_robot(served):
    from websockets.sync.client import connect

    it, service, warnings = served
    _wait(lambda: (it.execute("OpenHRP.play 5"), service.status()["robot"] is not None)[1])
    port = service.port
    for path in ("/state?sid=t1", "/ui?sid=t1"):
        with connect(f"ws://127.0.0.1:{port}{path}", open_timeout=20, max_size=None) as ws:
            ws.socket.shutdown(socket.SHUT_RDWR)  # the browser goes away without a goodbye
    t0 = it.pool.time
    it.execute("OpenHRP.play 40")
    assert it.pool.time == t0 + 40 and service.running
    # the viewer's thread ends under the loop's feet: one warning, the robot goes on (the service looks at the
    # viewer's thread once a second of wall-clock time: the robot ticks until it has)
    service._handle.close()
    it.execute("OpenHRP.play 40")
    assert it.pool.time == t0 + 80
    assert _wait(lambda: (it.execute("OpenHRP.play 5"), not service.running)[1], timeout=10.0)
    t1 = it.pool.time
    it.execute("OpenHRP.play 40")
    assert it.pool.time == t1 + 40
    assert len(warnings) == 1 and "the robot goes on" in warnings[0]


def test_a_port_in_use_is_a_clear_error(kin):
    from sotshell.web.service import WebError, WebService, is_loopback

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(WebError, match=f"cannot listen on 127.0.0.1:{port}"):
            WebService(kin.pool, "127.0.0.1", port).start()
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("0.0.0.0") and not is_loopback("no-such-host.invalid")


def test_cli_web_bad_address_is_reported():
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--web", "--web-host", "256.0.0.1",
                        "-c", "echo never"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "--web: cannot listen on 256.0.0.1:0" in r.stderr
    assert "never" not in r.stdout and "Traceback" not in r.stderr


# -- a real browser on a running demos/stand.sot --web -----------------------------------------------------------
def _chromium_or_skip() -> None:
    from sotshell.web.chromium import chromium_path

    if chromium_path() is None:
        pytest.skip("Chromium is not installed: apt-get install chromium (the --web page is checked in it)")


@pytest.mark.slow
def test_the_page_in_chromium_shows_the_robot_and_live_plots(tmp_path):
    _chromium_or_skip()
    from PIL import Image

    from sotshell.web.look import look

    env = dict(os.environ, SOTSHELL_WEB_LIGHT="1")
    cmd = [sys.executable, "-m", "sotshell.shell.cli", str(ROOT / "demos" / "stand.sot"), "--web",
           "-c", "new WebPlot plots", "-c", "plots.add dyn.com com", "-c", "plots.add featureComDes.errorIN com",
           "-c", "plots.add OpenHRP.zmp zmp", "-c", "plots.add taskCom.error errors", "-c", "OpenHRP.start"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        url = None
        for _ in range(50):
            line = proc.stdout.readline()
            m = re.match(r"web: (http://\S+)", line)
            if m:
                url = m.group(1)
                break
        assert url is not None and url.startswith("http://127.0.0.1:"), "no URL printed"
        port = int(url.rsplit(":", 1)[1].strip("/"))
        assert _listening(port) == ["127.0.0.1"]  # loopback only
        got = look(url, 800, 450, timeout=240)
        (tmp_path / "page.png").write_bytes(got.png)
        img = np.asarray(Image.open(io.BytesIO(got.png)).convert("RGB")).astype(int)
        h, w, _ = img.shape
        middle = img[h // 5: 4 * h // 5, w // 4: 3 * w // 5]  # the middle, left of the plot panel
        r, g, b = middle[..., 0], middle[..., 1], middle[..., 2]
        shell = (middle.min(axis=2) > 120)  # Talos's white shell: brighter than the grey floor, the dark sky
        orange = (r > 96) & (r - b > 60) & (g < r - 25)  # its grippers: nothing else on the page is orange
        assert shell.mean() > 0.003 and orange.sum() > 20, (
            f"the screenshot does not show the robot ({shell.mean():.4f} shell, {orange.sum()} orange pixels)")
        assert got.points_after > got.points_before > 0, f"no new plot samples in {got.watch_s:.1f} s"
        # the browser is gone (closed by look): the robot goes on
        t0 = json.loads(_get(url + "sot/status"))["time"]
        time.sleep(2)
        status = json.loads(_get(url + "sot/status"))
        assert status["time"] > t0 + 0.5 and status["failed"] is None
        assert proc.poll() is None
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 0, err
        assert "web: stopped" in out and "Traceback" not in err
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=30)


def test_cli_web_with_the_prompt():
    """--web and -i together: the URL, then the prompt; leaving the prompt ends the session (and the page)."""
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--web", "-i"], input="echo from the prompt\n",
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert re.search(r"^web: http://127\.0\.0\.1:\d+/", r.stdout, re.M) and "from the prompt" in r.stdout
    assert "Traceback" not in r.stderr
