"""Stand-in for the NAOqi Python SDK's `naoqi` module (see _fake_almotion)."""

from _fake_almotion import FakeLife, FakeMemory, FakeMotion, _INTEGERS, _STRINGS, life_present, log, refuse

MODULES = {"ALMotion": FakeMotion, "ALMemory": FakeMemory, "ALAutonomousLife": FakeLife}


def ALProxy(module, ip=None, port=None):
    """A proxy to `module`; ALMotion, ALMemory and ALAutonomousLife exist here."""
    entry = {"call": "ALProxy", "module": module, "ip": ip, "port": port}
    if module not in MODULES or (module == "ALAutonomousLife" and not life_present()):
        refuse(entry, "no module %r in the stand-in" % (module,))
    if (ip is None) != (port is None):
        refuse(entry, "give both the address and the port, or neither")
    if ip is not None and (not isinstance(ip, _STRINGS) or not ip):
        refuse(entry, "address %r is not a host name" % (ip,))
    if port is not None and (not isinstance(port, _INTEGERS) or isinstance(port, bool) or not 0 < port < 65536):
        refuse(entry, "port %r is not a TCP port" % (port,))
    log(entry)
    return MODULES[module]()
