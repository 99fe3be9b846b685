"""`utilitor serve [SCENARIO]`: a scenario run live in the browser, and a person at the wheel.

One port serves the viewer's page (``GET /``) and a websocket (``/ws``). The server steps a
:class:`utilitor.Simulation` in real time (simulated time follows the wall clock times a speed
factor) and sends every connection the run's description (``hello``), then, about 30 times a
second, the rows stepped since (``rows``: the viewer's columns, the events, and who drives).

A connection sends JSON objects, each with a ``type``:

- ``{"type": "drive", "robot": NAME, "volts": [e_right, e_left]}`` takes the robot's motors over
  (manual mode, overriding the behaviour synthesis; clamped to ±E_max; a ``manual_control`` event);
- ``{"type": "release", "robot": NAME}`` hands them back to the behaviours (``autonomous_control``);
- ``{"type": "pause"}``, ``{"type": "play"}``, ``{"type": "step"}`` (one control period, paused),
  ``{"type": "reset"}`` (the scenario from the start), ``{"type": "speed", "value": X}`` (0 < X ≤ 64).

Anything else — not JSON, not an object, an unknown type, a wrong field, over
:data:`MAX_MESSAGE` bytes — is answered with ``{"type": "error", "error": "…"}`` and ignored.

Security: the server binds 127.0.0.1 unless ``host`` says otherwise, and answers only requests
whose ``Host`` names the server and whose ``Origin``, if any, is the page's own (no other web
site can drive the robot). Bound to any other address it makes a random token, printed in the
page's address, without which the page and the websocket are refused (403).
"""

from __future__ import annotations

import asyncio
import collections
import errno
import hmac
import http
import json
import math
import secrets
import time
from typing import Any
from urllib.parse import parse_qs, urlsplit

from websockets.asyncio.server import ServerConnection, broadcast, serve
from websockets.exceptions import ConnectionClosed
from websockets.http11 import Request, Response

from utilitor import viewer
from utilitor.errors import UtilitorError
from utilitor.run import Scenario
from utilitor.simulation import Simulation

#: Longest message a connection may send, bytes; longer ones get an error.
MAX_MESSAGE = 4096
#: Wall seconds between the frames sent to the pages.
FRAME = 1 / 30
#: Simulated seconds stepped in one frame at most: a slow machine falls behind, never piles up work.
MAX_STEP = 1.0
#: Frames of rows a page that connects mid-run receives, at most (the path so far).
HISTORY = 3000
#: Hosts that are this machine: binding them needs no token.
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


class BadMessage(ValueError):
    """A message from a page that the server will not act on; its text is the reply."""


class LiveRun:
    """The simulation being served: real-time pacing, pause, step, reset, and who drives."""

    def __init__(self, scenario: Scenario, seed: int | None, duration: float | None, speed: float) -> None:
        self.scenario, self.seed, self.duration = scenario, seed, duration
        self.speed = speed
        self.reset()

    def reset(self) -> None:
        """The scenario from its start, running, every robot autonomous."""
        self.sim = Simulation.from_scenario(self.scenario, seed=self.seed, duration=self.duration, record=True)
        info = self.sim.info()
        self.robots = [viewer.robot_description(r) for r in info.summary["robots"]]
        self.names = {r["name"]: i for i, r in enumerate(self.robots)}
        self.manual: set[str] = set()
        self.history: collections.deque[str] = collections.deque(maxlen=HISTORY)
        self.paused = False
        self.period = info.summary["control_period"]
        self.hello = json.dumps(
            {
                "type": "hello",
                "run": {
                    "scenario": info.summary["scenario"],
                    "seed": info.summary["seed"],
                    "duration": info.summary["duration"],
                    "control_period": info.summary["control_period"],
                    "stride": 1,
                    "world": viewer.world_description(info.world),
                    "robots": self.robots,
                },
            },
            allow_nan=False,
        )
        self._rebase()

    def _rebase(self) -> None:
        """Real time restarts from now: simulated time = sim_start + speed·(wall − wall_start)."""
        self.wall_start, self.sim_start = time.monotonic(), self.sim.time

    def due(self) -> int:
        """Control periods to step now for simulated time to keep up with the wall clock."""
        if self.paused or self.sim.done:
            return 0
        period = self.period
        target = self.sim_start + self.speed * (time.monotonic() - self.wall_start)
        n = math.floor((target - self.sim.time) / period + 1e-9)
        if n * period > MAX_STEP:  # behind: drop the backlog rather than chase it
            n = max(1, int(MAX_STEP / period))
            self._rebase()
        return max(n, 0)

    def frame(self, steps: int) -> str:
        """Steps ``steps`` control periods and returns the ``rows`` message of what they made."""
        if steps:
            self.sim.step(steps)
        chunk = self.sim.drain()
        samples = ",".join(
            f"{json.dumps(r['name'])}:{viewer.rows_json(chunk.robots[r['name']], r)}" for r in self.robots
        )
        head = {
            "type": "rows",
            "t": self.sim.time,
            "events": chunk.events,
            "paused": self.paused,
            "done": self.sim.done,
            "speed": self.speed,
            "manual": sorted(self.manual),
        }
        message = json.dumps(head, allow_nan=False)[:-1] + ',"samples":{' + samples + "}}"
        if steps:
            self.history.append(message)
        return message

    def command(self, text: str | bytes) -> list[str]:
        """Acts on one message from a page; returns the messages every page is to be sent (the
        frame it made, after a reset the run's description first). Raises :class:`BadMessage`
        with the reply when it cannot."""
        if len(text) > MAX_MESSAGE:
            raise BadMessage(f"message of {len(text)} bytes; at most {MAX_MESSAGE}")
        try:
            msg = json.loads(text)
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise BadMessage(f"not JSON: {e}") from None
        if not isinstance(msg, dict) or not isinstance(msg.get("type"), str):
            raise BadMessage('expected an object with a "type"')
        kind = msg["type"]
        if kind == "drive":
            i = self._robot(msg)
            volts = msg.get("volts")
            if (
                not isinstance(volts, list)
                or len(volts) != 2
                or not all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in volts)
            ):
                raise BadMessage('drive: "volts" must be [e_right, e_left], two finite numbers (V)')
            limit = self.robots[i]["max_voltage"]
            self.sim.set_voltages([min(max(float(v), -limit), limit) for v in volts], robot=i)
            self.manual.add(self.robots[i]["name"])
        elif kind == "release":
            i = self._robot(msg)
            self.sim.release(robot=i)
            self.manual.discard(self.robots[i]["name"])
        elif kind in ("pause", "play"):
            self.paused = kind == "pause"
            self._rebase()
        elif kind == "step":
            self.paused = True
            return [self.frame(0 if self.sim.done else 1)]
        elif kind == "reset":
            self.reset()
            return [self.hello, self.frame(0)]
        elif kind == "speed":
            value = msg.get("value")
            if not isinstance(value, int | float) or isinstance(value, bool) or not 0 < value <= 64:
                raise BadMessage('speed: "value" must be a number in (0, 64]')
            self.speed = float(value)
            self._rebase()
        else:
            raise BadMessage(f"unknown type '{kind}'; one of drive, release, pause, play, step, reset, speed")
        return [self.frame(0)]

    def _robot(self, msg: dict[str, Any]) -> int:
        name = msg.get("robot")
        if not isinstance(name, str) or name not in self.names:
            raise BadMessage(f'{msg["type"]}: "robot" must be one of {", ".join(self.names)}')
        return self.names[name]


class Server:
    """The HTTP + websocket server of one :class:`LiveRun`."""

    def __init__(self, live: LiveRun, host: str, port: int, token: str | None) -> None:
        self.live, self.host, self.port, self.token = live, host, port, token
        self.clients: set[ServerConnection] = set()
        self.page = viewer.page(None, live=True)

    def url(self) -> str:
        """The page's address (with the token, when one is needed)."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/" + (f"?token={self.token}" if self.token else "")

    def check(self, connection: ServerConnection, request: Request) -> Response | None:
        """Serves the page, refuses what may not pass, lets websocket handshakes on /ws through."""
        where = urlsplit(request.path)
        if self.token is not None:
            given = parse_qs(where.query).get("token", [""])[0]
            if not hmac.compare_digest(given.encode(), self.token.encode()):
                return connection.respond(http.HTTPStatus.FORBIDDEN, "403: this server needs its token (?token=…)\n")
        host = request.headers.get("Host", "")
        if self.token is None and host.rsplit(":", 1)[0].strip("[]") not in LOCAL_HOSTS:
            return connection.respond(http.HTTPStatus.FORBIDDEN, f"403: unexpected Host '{host}'\n")
        origin = request.headers.get("Origin")
        if origin is not None and urlsplit(origin).netloc != host:
            return connection.respond(http.HTTPStatus.FORBIDDEN, f"403: websocket from another site ({origin})\n")
        if where.path in ("/", "/index.html"):
            response = connection.respond(http.HTTPStatus.OK, self.page)
            response.headers["Content-Type"] = "text/html; charset=utf-8"
            return response
        if where.path != "/ws":
            return connection.respond(http.HTTPStatus.NOT_FOUND, "404: the viewer is at /\n")
        return None

    async def handle(self, ws: ServerConnection) -> None:
        """One page: the run so far, then its commands until it goes."""
        self.clients.add(ws)
        try:
            await ws.send(self.live.hello)
            for message in list(self.live.history):
                await ws.send(message)
            async for text in ws:
                try:
                    replies = self.live.command(text)
                except BadMessage as e:
                    await ws.send(json.dumps({"type": "error", "error": str(e)}))
                    continue
                for message in replies:
                    broadcast(self.clients, message)
        except ConnectionClosed:
            pass
        finally:
            self.clients.discard(ws)

    async def pace(self) -> None:
        """Steps the run in real time and sends each frame to every page."""
        while True:
            await asyncio.sleep(FRAME)
            steps = self.live.due()
            if steps:
                broadcast(self.clients, self.live.frame(steps))

    async def run(self, ready: Any = None) -> None:
        try:
            server = await serve(self.handle, self.host, self.port, process_request=self.check, max_size=2**20)
        except OSError as e:
            why = "the port is in use" if e.errno == errno.EADDRINUSE else (e.strerror or str(e))
            raise UtilitorError(
                f"error: --port {self.port}: cannot listen on {self.host}:{self.port}: {why} "
                "(pick another with --port N, or --port 0 for any free one)"
            ) from None
        async with server:
            self.port = server.sockets[0].getsockname()[1]
            if ready is not None:
                ready(self)
            await self.pace()


def serve_scenario(
    scenario: str,
    host: str = "127.0.0.1",
    port: int = 8765,
    seed: int | None = None,
    duration: float | None = None,
    speed: float = 1.0,
    ready: Any = None,
) -> None:
    """Serves ``scenario`` live until interrupted; ``ready(server)`` is called once it listens."""
    live = LiveRun(Scenario.load(scenario), seed, duration, speed)
    token = None if host in LOCAL_HOSTS else secrets.token_urlsafe(16)
    asyncio.run(Server(live, host, port, token).run(ready))
