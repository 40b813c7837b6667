"""Stand-in for the qi Python SDK's `qi` module (see _fake_almotion)."""

import re

from _fake_almotion import FakeLife, FakeMemory, FakeMotion, _STRINGS, life_present, log, refuse


class Session(object):
    """A qi session that connects nowhere."""

    def __init__(self):
        self._url = None

    def connect(self, url):
        entry = {"call": "connect", "url": url}
        match = re.match(r"^tcp://([^:/]+):(\d+)$", url) if isinstance(url, _STRINGS) else None
        if match is None or not 0 < int(match.group(2)) < 65536:
            refuse(entry, "URL %r is not tcp://host:port" % (url,))
        self._url = url
        log(entry)

    def service(self, name):
        entry = {"call": "service", "name": name}
        if self._url is None:
            refuse(entry, "the session is not connected")
        services = {"ALMotion": FakeMotion, "ALMemory": FakeMemory, "ALAutonomousLife": FakeLife}
        if name not in services or (name == "ALAutonomousLife" and not life_present()):
            refuse(entry, "no service %r in the stand-in" % (name,))
        log(entry)
        return services[name]()
