"""Runs the script of a Choregraphe box the way NAOqi 2.x's box runtime
does, against the stand-ins of _fake_almotion, for stsc's tests.

    python choregraphe_box.py SCRIPT BOX_JSON [stop]

BOX_JSON is a JSON object {"parameters": {name: value}, "outputs":
{name: IO type}} read from the box's xar (type 1 is a bang, 3 a string).
The harness defines GeneratedClass (getParameter, session(), logger, one
method per output), loads the script, makes a MyClass and calls onLoad,
onInput_onStart and onUnload; with "stop", the box's onInput_onStop is
called while ALMotion plays the motion (open loop), or at the runtime
controller's tenth command (closed loop). Every parameter read, output
fired and log line is appended to the stand-ins' JSON log.

Runs under Python 2.7 and Python 3. Test code only: it moves no robot.
"""

import json
import sys

import _fake_almotion
import qi
from _fake_almotion import _STRINGS, log

BANG, STRING = 1, 3


class Logger(object):
    """The box's qi logger."""

    def _line(self, level, message):
        if not isinstance(message, _STRINGS):
            raise RuntimeError("logger.%s(%r): the message must be a string" % (level, message))
        log({"call": "logger." + level, "message": message})
        sys.stderr.write("[%s] %s\n" % (level, message))

    def info(self, message):
        self._line("info", message)

    def warning(self, message):
        self._line("warning", message)

    def error(self, message):
        self._line("error", message)


def _output(name, kind):
    def fire(*args):
        entry = {"call": "output", "name": name, "value": args[0] if args else None}
        if kind == BANG and args not in ((), (None,)):
            _fake_almotion.refuse(entry, "output %s is a bang; it takes no value, got %r" % (name, args))
        if kind == STRING and (len(args) != 1 or not isinstance(args[0], _STRINGS)):
            _fake_almotion.refuse(entry, "output %s takes one string, got %r" % (name, args))
        log(entry)
    return fire


def run(path, box, stop):
    parameters, outputs = box["parameters"], box["outputs"]

    class GeneratedClass(object):
        def __init__(self, autoBind=True):
            log({"call": "GeneratedClass.__init__", "autoBind": autoBind})
            self.logger = Logger()
            self._session = qi.Session()
            self._session.connect("tcp://127.0.0.1:9559")
            for name, kind in outputs.items():
                setattr(self, name, _output(name, kind))

        def getParameter(self, name):
            entry = {"call": "getParameter", "name": name}
            if name not in parameters:
                _fake_almotion.refuse(entry, "the box has no parameter %r" % (name,))
            entry["value"] = parameters[name]
            log(entry)
            return parameters[name]

        def session(self):
            return self._session

    with open(path) as f:
        code = compile(f.read(), path, "exec")
    namespace = {"__name__": "choregraphe_box", "GeneratedClass": GeneratedClass}
    exec(code, namespace)
    instance = namespace["MyClass"]()
    if stop:
        # onStop arrives while the motion plays.
        play = _fake_almotion.FakeMotion.angleInterpolationBezier

        def interrupted(motion, names, times, keys, _async=False):
            play(motion, names, times, keys)
            instance.onInput_onStop()

        _fake_almotion.FakeMotion.angleInterpolationBezier = interrupted
        command = _fake_almotion.FakeMotion.setAngles
        sent = [0]

        def commanded(motion, names, angles, fraction):
            command(motion, names, angles, fraction)
            sent[0] += 1
            if sent[0] == 10:
                instance.onInput_onStop()

        _fake_almotion.FakeMotion.setAngles = commanded
    instance.onLoad()
    instance.onInput_onStart()
    instance.onUnload()


if __name__ == "__main__":
    run(sys.argv[1], json.loads(open(sys.argv[2]).read()), sys.argv[3:] == ["stop"])
