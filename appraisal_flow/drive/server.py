"""The drive's web server (aiohttp): the page, from the package's ``static/`` files, and one
WebSocket for one driver, on 127.0.0.1 only, in a thread of its own beside the run.

Every URL is ``http://127.0.0.1:PORT/TOKEN/...`` with a random token: a request without it
is refused (404, as for any unknown path), so is one whose ``Host`` is not this server (a
DNS-rebinding page) and a socket opened from another page's ``Origin`` (403). One driver at a
time: a second socket is told the robot is taken, and closed. Every message is read by
``messages.read_message``; one refused is answered ``{"type": "refused"}`` and logged (a few
a second one a line, the rest counted: ``Refusals``), and changes nothing. One task sends
to the driver, a message at a time: the answers waiting (at most ``MAX_ANSWERS``), then the
newest frame; a driver that does not read is sent no more than its socket's buffers hold.
"""

from __future__ import annotations

import asyncio
import hmac
import json
import logging
import secrets
import threading
from collections import deque
from importlib.resources import files

from aiohttp import WSMsgType, web
from aiohttp.http_exceptions import HttpProcessingError
from aiohttp.log import server_logger

from appraisal_flow.drive.messages import Command, Refused, read_message
from appraisal_flow.drive.session import Session, log

HOST = "127.0.0.1"
POLICY = "default-src 'self'; img-src 'self' data:; connect-src 'self'"  # nothing from elsewhere
STATIC = {"index.html": "text/html", "drive.js": "text/javascript", "drive.css": "text/css"}
MAX_FRAME_BYTES = 64 * 1024  # aiohttp closes a socket whose frame is larger than this
START_TIMEOUT_S = 10.0
MAX_ANSWERS = 8  # answers waiting to be sent to the driver; more are dropped (it is not reading)
SHOWN_CHARS = 80  # of a value a client chose, in the log
MAX_REASON_CHARS = 200  # of why a message was refused (it may name the message's keys)
LOGGED_PER_S = 5  # refusals logged one a line each second; the others are counted


def shown(value: object, limit: int = SHOWN_CHARS) -> str:
    """A value a client chose (a path, a header, a reason naming its keys) as the log may
    hold it: its first ``limit`` characters, every control, non-ASCII and backslash
    character escaped, so that no forged line and no terminal escape sequence gets out."""
    text = str(value)
    cut = text[:limit].encode("unicode_escape").decode("ascii")
    return cut + "..." if len(text) > limit else cut


class Refusals:
    """Refused requests and messages in the drive's log: the first ``LOGGED_PER_S`` of each
    second one a line, the others counted and told in one line when the second ends
    (``tick``), so that a flood of them is no flood of lines."""

    def __init__(self):
        self.said = self.unsaid = 0

    def tell(self, message: str, *args) -> None:
        if self.said < LOGGED_PER_S:
            self.said += 1
            log.warning(message, *args)
        else:
            self.unsaid += 1

    def tick(self) -> None:
        if self.unsaid:
            log.warning(
                "refused %s more requests and messages in the last second", f"{self.unsaid:,}"
            )
        self.said = self.unsaid = 0


class HttpLog(logging.LoggerAdapter):
    """aiohttp's log of the requests it answers itself: a malformed one (a line over 8,190
    bytes, no ``Host``) is answered 400 by aiohttp and told here as a refusal in one line,
    not a traceback; anything else aiohttp logs as it does."""

    def __init__(self, refusals: Refusals):
        super().__init__(server_logger)
        self.refusals = refusals

    def exception(self, msg, *args, exc_info=True, **kwargs) -> None:
        if isinstance(exc_info, HttpProcessingError):
            self.refusals.tell("refused a malformed request: %s", shown(exc_info.message))
        else:
            super().exception(msg, *args, exc_info=exc_info, **kwargs)


class Server:
    """The page and its socket, served from a thread until ``stop()``."""

    def __init__(self, session: Session, port: int = 0):
        self.session, self.port = session, port
        self.token = secrets.token_urlsafe(18)
        self.loop = asyncio.new_event_loop()
        self._ready = threading.Event()
        self._failed: BaseException | None = None
        self._thread = threading.Thread(target=self._serve, name="drive-server", daemon=True)
        self._pages = {name: (files(__package__) / "static" / name).read_bytes() for name in STATIC}

    @property
    def url(self) -> str:
        return f"http://{HOST}:{self.port}/{self.token}/"

    def start(self) -> str:
        """Listen (port 0: any free one) and return the page's URL; ``OSError`` if the port
        cannot be had."""
        self._thread.start()
        self._ready.wait(START_TIMEOUT_S)
        if self._failed is not None:
            raise self._failed
        self.session.send = self._send_threadsafe
        return self.url

    def stop(self) -> None:
        self.session.send = lambda text: None
        if not self._thread.is_alive():
            return
        try:
            asyncio.run_coroutine_threadsafe(self._close(), self.loop).result(START_TIMEOUT_S)
        except Exception as exc:  # a socket that would not close: the thread ends anyway
            log.warning("the server did not close cleanly: %s", exc or type(exc).__name__)
        self.loop.call_soon_threadsafe(self.loop.stop)
        self._thread.join(START_TIMEOUT_S)

    def tell(self, message: dict) -> None:
        """A message to the driver's page, from any thread (the drive ended, say)."""
        self._send_threadsafe(json.dumps(message))

    # -- the server's thread ------------------------------------------------------------
    def _serve(self) -> None:
        asyncio.set_event_loop(self.loop)
        try:
            self.loop.run_until_complete(self._open())
        except BaseException as exc:  # the port is taken, say: start() raises it
            self._failed = exc
            self._ready.set()
            return
        self._ready.set()
        self.loop.run_forever()
        self.loop.close()

    async def _open(self) -> None:
        app = web.Application(middlewares=[self._guard], client_max_size=MAX_FRAME_BYTES)
        app.router.add_get("/{token}/socket", self._socket)
        app.router.add_get("/{token}/", self._page)
        app.router.add_get("/{token}/{name}", self._page)
        self._sockets: set[web.WebSocketResponse] = set()
        self._driver: web.WebSocketResponse | None = None
        self._outbox: str | None = None  # the newest frame not yet sent
        self._answers: deque[str] = deque()  # answers to the driver's messages, in order
        self._pending = asyncio.Event()
        self._refusals = Refusals()
        self._runner = web.AppRunner(
            app, access_log=None, handle_signals=False, logger=HttpLog(self._refusals)
        )
        await self._runner.setup()
        site = web.TCPSite(self._runner, HOST, self.port, reuse_address=True)
        await site.start()
        self.port = site._server.sockets[0].getsockname()[1]
        self._sender = asyncio.ensure_future(self._send_frames())
        self._summary = asyncio.ensure_future(self._summarise())

    async def _close(self) -> None:
        for ws in list(self._sockets):
            await ws.close()
        self._sender.cancel()
        self._summary.cancel()
        await self._runner.cleanup()
        self._refusals.tick()  # what the last second refused

    @web.middleware
    async def _guard(self, request: web.Request, handler):
        """The token, this server as ``Host``, and no other page's ``Origin``."""
        token = request.match_info.get("token", "")
        if not hmac.compare_digest(token.encode(), self.token.encode()):
            self._refusals.tell("refused a request without the token: %s", shown(request.path))
            raise web.HTTPNotFound()
        hosts = {f"{HOST}:{self.port}", f"localhost:{self.port}"}
        if request.host not in hosts:
            self._refusals.tell("refused a request for host %s", shown(request.host))
            raise web.HTTPForbidden()
        origin = request.headers.get("Origin")
        if origin is not None and origin not in {f"http://{h}" for h in hosts}:
            self._refusals.tell("refused a request from origin %s", shown(origin))
            raise web.HTTPForbidden()
        return await handler(request)

    async def _page(self, request: web.Request) -> web.Response:
        name = request.match_info.get("name", "index.html")
        if name not in STATIC:
            raise web.HTTPNotFound()
        headers = {
            "Cache-Control": "no-store",
            "Content-Security-Policy": POLICY,
            "Referrer-Policy": "no-referrer",
            "X-Content-Type-Options": "nosniff",
        }
        return web.Response(body=self._pages[name], content_type=STATIC[name], headers=headers)

    async def _socket(self, request: web.Request) -> web.WebSocketResponse:
        ws = web.WebSocketResponse(max_msg_size=MAX_FRAME_BYTES, heartbeat=10.0)
        await ws.prepare(request)
        self._sockets.add(ws)
        joined = False
        try:
            joined = self.session.join(ws)
            if not joined:
                await ws.send_json({"type": "taken", "why": "someone else is driving the robot"})
                return ws
            while not self.session.hello:  # the robot is still being built
                await asyncio.sleep(0.05)
            await ws.send_json(self.session.hello)
            self._driver = ws  # frames only after the hello, which tells how to draw them
            async for message in ws:
                self._take(message)
        except (ConnectionError, RuntimeError):
            pass  # the page went away while the robot was being built, or mid-send
        finally:
            self._sockets.discard(ws)
            if self._driver is ws:
                self._driver = None
                self._answers.clear()
            if joined:  # gone before its hello too: the robot is free again
                self.session.leave(ws)
                log.info("the driver left")
            await ws.close()
        return ws

    def _take(self, message) -> None:
        """One message from the driver's page, acted on or refused (logged, answered)."""
        if message.type not in (WSMsgType.TEXT, WSMsgType.BINARY):
            return  # aiohttp's own: close, error (it ends the socket itself)
        try:
            read = read_message(message.data, self.session.low, self.session.high)
        except Refused as why:
            self.session.refused += 1
            self._refusals.tell("refused a message: %s", shown(why, MAX_REASON_CHARS))
            self._answer({"type": "refused", "why": str(why)})
            return
        if isinstance(read, Command):
            self.session.steer(read.left, read.right)
        else:
            self.session.show(read.visible)

    def _answer(self, message: dict) -> None:
        """An answer to the driver, sent before the next frame; with ``MAX_ANSWERS`` already
        waiting (a driver that sends and does not read) it is dropped, so that what waits
        for one client stays bounded."""
        if self._driver is not None and len(self._answers) < MAX_ANSWERS:
            self._answers.append(json.dumps(message))
            self._pending.set()

    async def _summarise(self) -> None:
        while True:
            await asyncio.sleep(1.0)  # the second that Refusals counts in
            self._refusals.tick()

    def _send_threadsafe(self, text: str) -> None:
        """The newest frame for the driver; an older one not yet sent is dropped."""
        try:
            self.loop.call_soon_threadsafe(self._post, text)
        except RuntimeError:
            pass  # the server has stopped

    def _post(self, text: str) -> None:
        self._outbox = text
        self._pending.set()

    async def _send_frames(self) -> None:
        """The one sender to the driver: the answers waiting, then the newest frame; one
        message at a time, each sent (or failed) before the next is taken."""
        while True:
            await self._pending.wait()
            self._pending.clear()
            while self._answers or self._outbox is not None:
                if self._answers:
                    text = self._answers.popleft()
                else:
                    text, self._outbox = self._outbox, None
                if self._driver is not None and not self._driver.closed:
                    try:
                        await self._driver.send_str(text)
                    except (ConnectionError, RuntimeError):
                        pass  # the driver is leaving: its socket's handler says so
