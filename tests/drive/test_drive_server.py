"""The drive's server, in this process without a simulation: the token, the host and the
origin guard it, one driver at a time, and no message (garbage included) makes it fall."""

from __future__ import annotations

import asyncio
import base64
import gc
import json
import logging
import os
import re
import socket
import struct
import time

import aiohttp
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from appraisal_flow.drive.messages import MAX_BYTES, Command, Refused, read_message
from appraisal_flow.drive.server import HOST, Server
from appraisal_flow.drive.session import Session

HELLO = {"type": "hello", "low": -20.0, "high": 20.0}
TIMEOUT = aiohttp.ClientTimeout(total=10)


def _serving():
    session = Session(-20.0, 20.0)
    session.hello = HELLO
    server = Server(session)
    server.start()
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="module")
def server():
    yield from _serving()


@pytest.fixture
def own_server():
    """A server of the test's own, whose log holds only what the test did to it."""
    yield from _serving()


def _raw(server, request: bytes) -> bytes:
    """The status line the server answers ``request`` with, sent as it is over a socket."""
    with socket.create_connection((HOST, server.port), timeout=10) as client:
        client.sendall(request)
        return client.recv(64).split(b"\r\n")[0]


def _drive_log(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.name == "appraisal_flow.drive"]


def _run(coroutine):
    return asyncio.run(asyncio.wait_for(coroutine, 20))


async def _status(url: str, **headers) -> int:
    async with aiohttp.ClientSession(timeout=TIMEOUT) as client:
        async with client.get(url, headers=headers) as response:
            return response.status


def test_the_page_is_served_with_its_token_and_refused_without(server):
    assert _run(_status(server.url)) == 200
    assert _run(_status(server.url + "drive.js")) == 200
    wrong = server.url.replace(server.token, "x" * len(server.token))
    assert _run(_status(wrong)) == 404
    assert _run(_status(wrong + "socket")) == 404
    assert _run(_status(f"http://127.0.0.1:{server.port}/")) == 404
    assert _run(_status(server.url + "../run.json")) == 404


def test_another_host_or_another_pages_origin_is_refused(server):
    assert _run(_status(server.url, Host="evil.example:80")) == 403  # DNS rebinding
    assert _run(_status(server.url + "socket", Origin="http://evil.example")) == 403
    assert _run(_status(server.url, Origin=f"http://127.0.0.1:{server.port}")) == 200


async def _hello(ws) -> dict:
    return json.loads((await ws.receive(timeout=10)).data)


async def _seat_free(server) -> bool:
    """Until the last driver has left (its socket's end reaches the server a moment later)."""
    for _ in range(500):
        if server.session.driver is None:
            return True
        await asyncio.sleep(0.01)
    return False


def test_a_second_connection_is_told_the_robot_is_taken(server):
    async def two():
        await _seat_free(server)
        async with aiohttp.ClientSession(timeout=TIMEOUT) as client:
            async with client.ws_connect(server.url + "socket") as first:
                assert (await _hello(first))["type"] == "hello"
                async with client.ws_connect(server.url + "socket") as second:
                    taken = await _hello(second)
                    closed = await second.receive(timeout=10)
                await first.send_str(json.dumps({"type": "command", "left": 5, "right": -5}))
                await asyncio.sleep(0.2)
                return taken, closed.type, server.session.command

    taken, closed, command = _run(two())
    assert taken["type"] == "taken"
    assert closed in (aiohttp.WSMsgType.CLOSE, aiohttp.WSMsgType.CLOSED)
    assert command == (5.0, -5.0)  # the first still drives
    assert _run(_seat_free(server))  # and left when it closed


messages = st.one_of(
    st.text(max_size=200),
    st.binary(max_size=200),
    st.recursive(
        st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=20),
        lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner),
        max_leaves=10,
    ).map(json.dumps),
    st.fixed_dictionaries(
        {
            "type": st.sampled_from(["command", "visibility", "x"]),
            "left": st.floats() | st.integers() | st.text(max_size=3),
            "right": st.floats(-30, 30),
        }
    ).map(json.dumps),
    st.just("x" * (MAX_BYTES + 1)),
)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(messages)
def test_reading_a_message_refuses_or_gives_one_within_the_range(text):
    try:
        message = read_message(text, -20.0, 20.0)
    except Refused as why:
        assert str(why)
        return
    if isinstance(message, Command):
        assert -20 <= message.left <= 20 and -20 <= message.right <= 20


@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.lists(messages, min_size=1, max_size=8))
def test_garbage_over_the_socket_is_refused_and_the_server_goes_on(server, garbage):
    async def flood():
        await _seat_free(server)
        async with aiohttp.ClientSession(timeout=TIMEOUT) as client:
            async with client.ws_connect(server.url + "socket") as ws:
                await _hello(ws)
                for item in garbage:
                    if isinstance(item, bytes):
                        await ws.send_bytes(item)
                    else:
                        await ws.send_str(item)
                await ws.send_str(json.dumps({"type": "command", "left": 3, "right": 4}))
                for _ in range(500):
                    if server.session.command == (3.0, 4.0):
                        return True
                    await asyncio.sleep(0.01)
                return False

    assert _run(flood())  # it still reads and acts on the driver's messages


def test_oversized_and_out_of_range_messages_are_refused_and_logged(own_server, caplog):
    async def send(*texts):
        async with aiohttp.ClientSession(timeout=TIMEOUT) as client:
            async with client.ws_connect(own_server.url + "socket") as ws:
                await _hello(ws)
                for text in texts:
                    await ws.send_str(text)
                return [json.loads((await ws.receive(timeout=5)).data) for _ in texts]

    texts = ["y" * 60_000, '{"type": "command", "left": 21, "right": 0}', "{"]
    answers = _run(send(*texts))
    assert [a["type"] for a in answers] == ["refused"] * 3
    assert "outside the motors' range [-20, 20]" in answers[1]["why"]
    assert sum("refused a message" in r.getMessage() for r in caplog.records) == 3


FORGED = "\x1b]0;pwned\x07\ndrive: the driver left\r\u202e"


def test_what_a_client_chose_is_logged_escaped(own_server, caplog):
    path = "/%1b]0;pwned%07%0adrive:%20the%20driver%20left%0d%e2%80%ae/x"
    assert _raw(own_server, f"GET {path} HTTP/1.1\r\nHost: {HOST}\r\n\r\n".encode()) == (
        b"HTTP/1.1 404 Not Found"
    )
    page = f"GET /{own_server.token}/ HTTP/1.1\r\nHost: "
    assert _raw(own_server, (page + "\u202eevil\r\n\r\n").encode()).endswith(b"403 Forbidden")

    async def send():
        async with aiohttp.ClientSession(timeout=TIMEOUT) as client:
            async with client.ws_connect(own_server.url + "socket") as ws:
                await _hello(ws)
                await ws.send_str(json.dumps({"type": "command", "left": 1, "right": 1, FORGED: 1}))
                return json.loads((await ws.receive(timeout=5)).data)

    assert _run(send())["type"] == "refused"
    lines = _drive_log(caplog)
    refused = [line for line in lines if line.startswith("refused")]
    assert len(refused) == 3, lines
    assert all(c.isprintable() and c.isascii() for line in lines for c in line), lines
    assert sum("\\x1b]0;pwned\\x07\\ndrive: the driver left\\r\\u202e" in r for r in refused) == 2
    assert "\\u202eevil" in refused[1]


class _Unread:
    """The driver's WebSocket opened by hand over a socket with a small receive buffer, that
    reads only when asked (aiohttp's client reads ahead): a driver that sends and never reads."""

    def __init__(self, server):
        self.client = socket.socket()
        self.client.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        self.client.settimeout(10)
        self.client.connect((HOST, server.port))
        key = base64.b64encode(os.urandom(16)).decode()
        self.client.sendall(
            f"GET /{server.token}/socket HTTP/1.1\r\nHost: {HOST}:{server.port}\r\n"
            "Upgrade: websocket\r\nConnection: Upgrade\r\n"
            f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n".encode()
        )
        self.read = b""
        while b"\r\n\r\n" not in self.read:
            self.read += self.client.recv(4096)
        self.read = self.read.split(b"\r\n\r\n", 1)[1]

    def send(self, text: str, times: int = 1) -> None:
        """``text`` in ``times`` text frames (masked with zeros: the mask a client must send)."""
        data = text.encode()
        size = bytes([0x80 | len(data)]) if len(data) < 126 else b"\xfe" + len(data).to_bytes(2)
        self.client.sendall((b"\x81" + size + b"\0\0\0\0" + data) * times)

    def messages(self, quiet_s: float = 2.0) -> list[dict]:
        """Every text message the server sent, read until it has been quiet ``quiet_s``."""
        self.client.settimeout(quiet_s)
        try:
            while chunk := self.client.recv(1 << 16):
                self.read += chunk
        except TimeoutError:
            pass
        texts, data = [], self.read
        while len(data) >= 2:
            opcode, size, start = data[0] & 0x0F, data[1] & 0x7F, 2
            if size == 126:
                size, start = int.from_bytes(data[2:4]), 4
            elif size == 127:
                size, start = int.from_bytes(data[2:10]), 10
            if opcode == 1:
                texts.append(json.loads(data[start : start + size]))
            data = data[start + size :]
        return texts

    def cut(self) -> None:
        """Gone without a goodbye (a reset, its unread data dropped)."""
        self.client.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        self.client.close()


def _until(condition, timeout: float = 60.0) -> None:
    """Until ``condition()`` holds (a flood takes its time on a loaded machine)."""
    end = time.monotonic() + timeout
    while not condition() and time.monotonic() < end:
        time.sleep(0.01)


FLOOD = 5_000  # refused messages of ~1 KB, their answers as long (the reason names the key)
REFUSED = json.dumps({"type": "command", "left": 1, "right": 1, "k" * 900: 0})


def test_a_driver_that_sends_and_never_reads_is_not_queued_an_answer_a_message(own_server):
    driver = _Unread(own_server)
    driver.send(REFUSED, FLOOD)
    driver.send(json.dumps({"type": "command", "left": 3, "right": 4}))
    _until(lambda: own_server.session.command == (3.0, 4.0))
    assert own_server.session.refused == FLOOD  # all read, all refused
    answers = [m for m in driver.messages() if m["type"] == "refused"]
    driver.cut()
    assert 0 < len(answers) < FLOOD / 2  # what the buffers held then, not one a message


def test_a_driver_gone_with_answers_unsent_leaves_no_traceback(own_server, caplog):
    driver = _Unread(own_server)
    driver.send(REFUSED, FLOOD)
    _until(lambda: own_server.session.refused == FLOOD)
    driver.cut()
    assert _run(_seat_free(own_server))
    time.sleep(0.5)
    gc.collect()  # a task's unretrieved exception is told when the task is collected
    assert [r.getMessage() for r in caplog.records if r.levelno >= logging.ERROR] == []


def test_a_flood_of_refusals_is_counted_and_told_in_a_few_lines(own_server, caplog):
    driver = _Unread(own_server)
    driver.send("{", FLOOD)
    _until(lambda: own_server.session.refused == FLOOD)
    driver.cut()
    own_server.stop()  # it tells what its last second refused
    lines = [line for line in _drive_log(caplog) if line.startswith("refused")]
    one_each = [line for line in lines if line.startswith("refused a message")]
    counts = [re.fullmatch(r"refused ([\d,]+) more .* in the last second", line) for line in lines]
    counted = [int(found[1].replace(",", "")) for found in counts if found]
    assert len(lines) < 20 and len(one_each) + sum(counted) == FLOOD, lines


def test_malformed_requests_are_answered_400_and_logged_in_a_line(own_server, caplog):
    long_url = f"GET /{own_server.token}/{'a' * 9000} HTTP/1.1\r\nHost: {HOST}\r\n\r\n"
    assert _raw(own_server, long_url.encode()) == b"HTTP/1.0 400 Bad Request"
    no_host = f"GET /{own_server.token}/ HTTP/1.1\r\n\r\n"
    assert _raw(own_server, no_host.encode()) == b"HTTP/1.0 400 Bad Request"
    assert _run(_status(own_server.url)) == 200  # it goes on
    assert [r for r in caplog.records if r.exc_info or r.levelno >= logging.ERROR] == []
    lines = _drive_log(caplog)
    assert len(lines) == 2 and all(
        line.startswith("refused a malformed request: ") for line in lines
    )
    assert "8190 bytes" in lines[0] and "Host" in lines[1]


def test_a_server_stopped_with_its_page_open_can_listen_on_its_port_again_at_once():
    first = next(servers := _serving())
    port = first.port
    page = socket.create_connection((HOST, port), timeout=10)  # a page kept alive
    page.sendall(f"GET /{first.token}/ HTTP/1.1\r\nHost: {HOST}:{port}\r\n\r\n".encode())
    assert page.recv(64).startswith(b"HTTP/1.1 200")
    servers.close()  # the server closes the page's connection first: its side waits
    while page.recv(1 << 16):  # the page reads to the end, then closes its side
        pass
    page.close()
    again = Server(Session(-20.0, 20.0), port)
    try:
        assert again.start() == f"http://{HOST}:{port}/{again.token}/"
        with pytest.raises(OSError, match="address already in use"):  # not while it listens
            Server(Session(-20.0, 20.0), port).start()
    finally:
        again.stop()
