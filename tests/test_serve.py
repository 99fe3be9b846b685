"""`utilitor serve`: the live view in a real browser, tele-operation, and a server that bad
messages do not bring down. The server runs as a user starts it, in its own process."""

from __future__ import annotations

import contextlib
import json
import math
import re
import select
import subprocess
import time
import urllib.error
import urllib.request
from urllib.parse import urlsplit

import pytest
import utilitor
from conftest import _cli
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect


@contextlib.contextmanager
def serving(*args: str):
    """Starts `utilitor serve ARGS --port 0` and yields the page's address it prints."""
    p = subprocess.Popen(
        [_cli(), "serve", *args, "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        ready, _, _ = select.select([p.stdout], [], [], 60)
        assert ready, "the server printed no address within 60 s"
        line = p.stdout.readline()
        match = re.search(r"http://\S+", line)
        assert match, (line, p.stderr.read() if p.poll() is not None else "")
        yield match.group(0)
        assert p.poll() is None, f"the server stopped: {p.stderr.read()}"
    finally:
        p.terminate()
        p.wait(timeout=10)


def ws_url(page_url: str) -> str:
    """The websocket of the page at ``page_url`` (with its token, if any)."""
    parts = urlsplit(page_url)
    return f"ws://{parts.netloc}/ws" + (f"?{parts.query}" if parts.query else "")


def until(ws, test, seconds: float = 20.0) -> dict:
    """The first message from the server for which ``test`` holds."""
    deadline = time.monotonic() + seconds
    while True:
        msg = json.loads(ws.recv(timeout=max(0.01, deadline - time.monotonic())))
        if test(msg):
            return msg


def errand_volts() -> float:
    """E_max of the errand's robot, from the scenario (not from the page)."""
    info = utilitor.Simulation.from_scenario("errand").info()
    return info.summary["robots"][0]["spec"]["driver"]["max_voltage"]


def test_arrows_drive_the_robot_and_a_hands_it_back(browser):
    e_max = errand_volts()
    with serving("errand") as url:
        page, errors = browser()
        page.goto(url)
        state = "window.utilitorViewer && window.utilitorViewer.state()"
        page.wait_for_function(f"{state} && {state}.t > 0.5")
        assert page.text_content("#mode") == "autonomous"
        assert page.evaluate(state)["playing"]  # a live run plays

        page.keyboard.down("ArrowUp")
        # manual: both motors at the arrow's share of E_max, whatever the behaviours want
        volts = f"[{state}.robots[0].e_right, {state}.robots[0].e_left]"
        page.wait_for_function(f"{volts}.every(e => Math.abs(e - {0.6 * e_max}) < 1e-3)")
        start = page.evaluate(state)
        page.wait_for_function(f"{state}.t > {start['t'] + 2.0}")
        moved = page.evaluate(state)
        page.keyboard.up("ArrowUp")
        assert page.text_content("#mode") == "manual"
        a, b = start["robots"][0], moved["robots"][0]
        dx, dy = b["x"] - a["x"], b["y"] - a["y"]
        forward = dx * math.cos(a["phi"]) + dy * math.sin(a["phi"])
        sideways = -dx * math.sin(a["phi"]) + dy * math.cos(a["phi"])
        assert forward > 0.5 and abs(sideways) < 0.05 * forward and abs(b["phi"] - a["phi"]) < 0.02

        # the left arrow spins it on the spot, away from the goal the errand is heading for
        page.keyboard.down("ArrowLeft")
        page.wait_for_function(f"{state}.robots[0].phi > {b['phi'] + 0.8}")
        page.keyboard.up("ArrowLeft")
        page.wait_for_function(f"{volts}.every(e => e === 0)")

        page.keyboard.press("a")
        page.wait_for_function("document.querySelector('#mode').textContent === 'autonomous'")
        released = page.evaluate(state)
        # the behaviours drive again: not the 0 V the person left, and the robot goes on
        page.wait_for_function(f"{state}.t > {released['t'] + 1.0}")
        after = page.evaluate(state)["robots"][0]
        assert (after["e_right"], after["e_left"]) != (0, 0)
        assert math.hypot(after["x"] - released["robots"][0]["x"], after["y"] - released["robots"][0]["y"]) > 0.05
        events = page.eval_on_selector_all("#events li", "ls => ls.map(l => l.dataset.type)")
        manual = events.index("manual_control")
        assert "autonomous_control" in events[manual:]
        assert errors == []


# A gamepad as the Gamepad API reports one: headless Chromium has none, so the page is given this
# stand-in before it loads, and the test moves its stick and presses its buttons.
FAKE_PAD = """
window.pad = { axes: [0, 0, 0, 0], buttons: Array.from({ length: 16 }, () => ({ pressed: false, value: 0 })) };
navigator.getGamepads = () => [Object.assign({ id: "test pad", index: 0, connected: true }, window.pad)];
"""


def test_a_gamepad_stick_drives_the_robot_and_its_first_button_hands_it_back(browser):
    e_max = errand_volts()
    with serving("errand") as url:
        page, errors = browser()
        page.add_init_script(FAKE_PAD)
        page.goto(url)
        state = "window.utilitorViewer && window.utilitorViewer.state()"
        volts = f"[{state}.robots[0].e_right, {state}.robots[0].e_left]"
        page.wait_for_function(f"{state} && {state}.t > 0.5")
        # inside the dead zone nothing happens: the behaviours keep the wheel
        page.evaluate("window.pad.axes[1] = -0.1")
        page.wait_for_timeout(300)
        assert page.text_content("#mode") == "autonomous"
        # full forward on the left stick (up is −1): both motors at the drive share of E_max
        page.evaluate("window.pad.axes[1] = -1")
        page.wait_for_function(f"{volts}.every(e => Math.abs(e - {0.6 * e_max}) < 1e-3)")
        assert page.text_content("#mode") == "manual"
        # stick left (−1): the turn share as a difference, right motor faster
        page.evaluate("window.pad.axes[1] = 0; window.pad.axes[0] = -1")
        page.wait_for_function(f"{volts}[0] > 0.35 * {e_max} && {volts}[1] < -0.35 * {e_max}")
        # the stick let go: 0 V, still manual
        page.evaluate("window.pad.axes[0] = 0")
        page.wait_for_function(f"{volts}.every(e => e === 0)")
        page.evaluate("window.pad.buttons[0] = { pressed: true, value: 1 }")
        page.wait_for_function("document.querySelector('#mode').textContent === 'autonomous'")
        events = "[...document.querySelectorAll('#events li')].map(l => l.dataset.type)"
        page.wait_for_function(f"{events}.includes('autonomous_control')")
        events = page.eval_on_selector_all("#events li", "ls => ls.map(l => l.dataset.type)")
        assert events.index("manual_control") < events.index("autonomous_control")
        assert errors == []


def test_bad_messages_get_an_error_and_the_server_goes_on():
    with serving("errand") as url, connect(ws_url(url)) as ws:
        assert json.loads(ws.recv(timeout=20))["type"] == "hello"
        bad = {
            "not json": "not JSON",
            "[1, 2]": '"type"',
            '{"type": 3}': '"type"',
            '{"type": "fly"}': "unknown type 'fly'",
            '{"type": "drive", "robot": "ivwan", "volts": "fast"}': '"volts"',
            '{"type": "drive", "robot": "ivwan", "volts": [NaN, 1]}': '"volts"',
            '{"type": "drive", "robot": "ivwan", "volts": [true, 1]}': '"volts"',
            '{"type": "drive", "robot": "nobody", "volts": [1, 1]}': '"robot" must be one of ivwan',
            '{"type": "speed", "value": -1}': '"value"',
            '{"type": "pause", "pad": "' + "x" * 5000 + '"}': "at most 4096",
            b"\xff\xfe\x00": "not JSON",
        }
        for message, says in bad.items():
            ws.send(message)
            reply = until(ws, lambda m: m["type"] == "error")
            assert says in reply["error"], (message, reply)
        ws.send('{"type": "pause"}')
        assert until(ws, lambda m: m["type"] == "rows" and m["paused"])["manual"] == []
    # a message past the websocket's own limit (1 MiB) closes that connection, not the server
    with serving("errand") as url:
        with connect(ws_url(url), max_size=None) as ws:
            ws.recv(timeout=20)
            ws.send("x" * (2 << 20))
            with pytest.raises(ConnectionClosed) as closed:
                until(ws, lambda m: False)
            assert closed.value.rcvd.code == 1009  # message too big
        with connect(ws_url(url)) as ws:
            assert json.loads(ws.recv(timeout=20))["type"] == "hello"


def test_pause_step_and_reset():
    with serving("errand") as url, connect(ws_url(url)) as ws:
        hello = json.loads(ws.recv(timeout=20))
        period = hello["run"]["control_period"]
        ws.send('{"type": "pause"}')
        t = until(ws, lambda m: m["type"] == "rows" and m["paused"])["t"]
        for k in (1, 2):
            ws.send('{"type": "step"}')
            rows = until(ws, lambda m: m["type"] == "rows" and m["samples"]["ivwan"].get("t"))
            assert rows["t"] == pytest.approx(t + k * period) and rows["samples"]["ivwan"]["t"] == [
                pytest.approx(t + (k - 1) * period, abs=1e-6)
            ]
        ws.send('{"type": "reset"}')
        assert until(ws, lambda m: m["type"] in ("hello", "error"))["type"] == "hello"
        assert until(ws, lambda m: m["type"] == "rows")["t"] == 0.0


def test_simulated_time_follows_the_wall_clock_times_the_speed():
    with serving("errand", "--speed", "4") as url, connect(ws_url(url)) as ws:
        ws.recv(timeout=20)
        first = until(ws, lambda m: m["type"] == "rows")
        wall = time.monotonic()
        last = until(ws, lambda m: m["type"] == "rows" and m["t"] > first["t"] + 6.0)
        ratio = (last["t"] - first["t"]) / (time.monotonic() - wall)
        assert 3.0 < ratio < 5.0, ratio


def test_another_site_may_not_connect():
    with serving("errand") as url:
        with pytest.raises(InvalidStatus) as refused:
            connect(ws_url(url), origin="http://elsewhere.example")
        assert refused.value.response.status_code == 403


def test_binding_beyond_this_machine_needs_the_printed_token():
    with serving("errand", "--host", "0.0.0.0") as url:
        assert "?token=" in url
        port = re.search(r":(\d+)/", url).group(1)
        bare = f"http://127.0.0.1:{port}/"
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(bare, timeout=10)
        assert refused.value.code == 403
        with pytest.raises(InvalidStatus) as refused_ws:
            connect(f"ws://127.0.0.1:{port}/ws")
        assert refused_ws.value.response.status_code == 403
        with pytest.raises(InvalidStatus):
            connect(f"ws://127.0.0.1:{port}/ws?token=wrong")
        token = url.split("?token=")[1]
        with urllib.request.urlopen(f"{bare}?token={token}", timeout=10) as page:
            assert page.status == 200 and "utilitor" in page.read().decode()
        with connect(f"ws://127.0.0.1:{port}/ws?token={token}") as ws:
            assert json.loads(ws.recv(timeout=20))["type"] == "hello"


def test_a_port_in_use_is_a_one_line_error(cli):
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        r = cli("serve", "errand", "--port", str(port))
    assert r.code == 2 and len(r.err.strip().splitlines()) == 1, r.err
    assert f"--port {port}: cannot listen on 127.0.0.1:{port}: the port is in use" in r.err and "--port 0" in r.err
