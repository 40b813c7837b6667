# stsc's link to its simulated NAO (`stsc simulate --run`). The `naoqi` and
# `qi` modules beside this file send every NAOqi call through it to stsc,
# over the loopback socket stsc named in the environment, one JSON object
# per line; `install_clock` puts the time module on the simulation's clock.
# Python 2.7 and 3.
import json
import os
import socket
import sys
import threading
import time as _time

# Clock reads the script may make without simulated time passing; after
# that each read asks stsc to let a millisecond pass (a loop that waits on
# the clock without sleeping would otherwise never end).
_FREE_READS = 200


class _Link(object):
    def __init__(self, address, token):
        host, port = address.rsplit(":", 1)
        self.sock = socket.create_connection((host, int(port)))
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.buffer = b""
        self.lock = threading.Lock()
        self.now = 0.0
        self.reads = 0
        self.request({"op": "hello", "token": token, "python": sys.version.split()[0], "pid": os.getpid()})

    def _line(self):
        while b"\n" not in self.buffer:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise RuntimeError("stsc's simulated NAO closed the connection")
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return line

    def request(self, message):
        try:
            data = json.dumps(message, allow_nan=False, default=_plain)
        except ValueError:
            raise RuntimeError("stsc's simulated NAO takes finite numbers only (no nan or inf)")
        with self.lock:
            self.sock.sendall(data.encode("utf-8") + b"\n")
            reply = json.loads(self._line().decode("utf-8"))
        t = reply.get("t")
        if t is not None and t != self.now:
            self.now = t
            self.reads = 0
        if "error" in reply:
            raise RuntimeError(reply["error"])
        return reply

    def call(self, service, method, args, post):
        reply = self.request({"op": "call", "service": service, "method": method, "args": list(args), "post": post})
        if post:
            return reply.get("task"), reply.get("ok")
        return reply.get("ok")


def _plain(value):
    """JSON for what json does not know: numbers and sequences of other types
    (numpy's, for example)."""
    if hasattr(value, "__float__"):
        return float(value)
    if hasattr(value, "__iter__"):
        return list(value)
    raise TypeError("stsc's simulated NAO cannot send %r" % (value,))


_link = None


def link():
    """The connection to stsc (made on first use)."""
    global _link
    if _link is None:
        address = os.environ.pop("STSC_NAOQI_ADDRESS", None)
        token = os.environ.pop("STSC_NAOQI_TOKEN", None)
        if address is None:
            raise RuntimeError("stsc's NAOqi shim runs only under `stsc simulate --run`")
        _link = _Link(address, token)
    return _link


def call(service, method, args, post=False):
    return link().call(service, method, args, post)


def service(name):
    """The methods of service `name`; NAOqi's RuntimeError if it has none."""
    return link().request({"op": "service", "name": name}).get("ok")


def note(text):
    link().request({"op": "note", "text": text})


# The simulation's clock: seconds of simulated time since the script
# started. time.time() counts from the script's start too (not from 1970):
# a date would leave a double only about 0.2 us of resolution, and a
# script's time arithmetic (and its controller's decisions) would then
# depend on rounding.
_epoch = 0.0


def _now():
    current = link()
    current.reads += 1
    if current.reads > _FREE_READS:
        current.request({"op": "spin"})
    return current.now


def sim_sleep(seconds):
    seconds = float(seconds)
    if seconds != seconds or seconds < 0.0:
        raise ValueError("sleep length must be non-negative")
    link().request({"op": "sleep", "s": seconds})


def sim_time():
    return _epoch + _now()


def sim_monotonic():
    return _now()


def install_clock():
    """Replaces time.sleep, time.time, time.monotonic, time.perf_counter
    (and their _ns forms, and Python 2's time.clock) with the simulation's."""
    if getattr(_time, "_stsc_clock", False):
        return
    _time.sleep = sim_sleep
    _time.time = sim_time
    for name in ("monotonic", "perf_counter", "clock"):
        if hasattr(_time, name):
            setattr(_time, name, sim_monotonic)
    if hasattr(_time, "time_ns"):
        _time.time_ns = lambda: int(round(sim_time() * 1e9))
    for name in ("monotonic_ns", "perf_counter_ns"):
        if hasattr(_time, name):
            setattr(_time, name, lambda: int(round(_now() * 1e9)))
    _time._stsc_clock = True
