"""A stand-in NAO behind a real libqi session, for stsc's tests of the
`--runtime qi` scripts with PyPI's `qi` package (SoftBank's LibQi Python
bindings).

    python3 serve.py

Starts a standalone qi application listening on a free local port,
registers ALMotion, ALMemory and (unless $STSC_FAKE_LIFE is "absent")
ALAutonomousLife services backed by the stand-ins of _fake_almotion (same
checks, same JSON log, same scripted robot state), prints
"ready tcp://127.0.0.1:PORT" and serves until it is killed. Every call a
script makes crosses real libqi messaging: its lists are serialised,
sent over TCP and converted back to Python values here.

This file lives in its own folder so that `import qi` finds the real
package, not the stand-in qi.py one folder up. Test code only: it moves no
robot.
"""

import os
import sys

import qi

sys.path.append(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import _fake_almotion as fake  # noqa: E402


class Motion(object):
    """ALMotion: the calls stsc's scripts make, each one the stand-in's."""

    def __init__(self):
        self._motion = fake.FakeMotion()

    def stiffnessInterpolation(self, names, stiffnessLists, timeLists):
        self._motion.stiffnessInterpolation(names, stiffnessLists, timeLists)

    def angleInterpolationBezier(self, jointNames, times, controlPoints):
        self._motion.angleInterpolationBezier(jointNames, times, controlPoints)

    def angleInterpolation(self, names, angleLists, timeLists, isAbsolute):
        self._motion.angleInterpolation(names, angleLists, timeLists, isAbsolute)

    def getAngles(self, names, useSensors):
        return self._motion.getAngles(names, useSensors)

    def getBreathEnabled(self, pChain):
        return self._motion.getBreathEnabled(pChain)

    def setBreathEnabled(self, pChain, pIsEnabled):
        self._motion.setBreathEnabled(pChain, pIsEnabled)

    def getIdlePostureEnabled(self, pChain):
        return self._motion.getIdlePostureEnabled(pChain)

    def setIdlePostureEnabled(self, pChain, pIsEnabled):
        self._motion.setIdlePostureEnabled(pChain, pIsEnabled)

    def killTasksUsingResources(self, resourceNames):
        self._motion.killTasksUsingResources(resourceNames)

    def changeAngles(self, names, changes, fractionMaxSpeed):
        self._motion.changeAngles(names, changes, fractionMaxSpeed)


class Memory(object):
    def __init__(self):
        self._memory = fake.FakeMemory()

    def getListData(self, keys):
        return self._memory.getListData(keys)


class Life(object):
    def __init__(self):
        self._life = fake.FakeLife()

    def getAutonomousAbilityEnabled(self, autonomousAbility):
        return self._life.getAutonomousAbilityEnabled(autonomousAbility)

    def setAutonomousAbilityEnabled(self, autonomousAbility, enabled):
        self._life.setAutonomousAbilityEnabled(autonomousAbility, enabled)


def main():
    app = qi.Application(["stsc-stand-in-robot", "--qi-standalone", "--qi-listen-url=tcp://127.0.0.1:0"])
    app.start()
    session = app.session
    session.registerService("ALMotion", Motion())
    session.registerService("ALMemory", Memory())
    if fake.life_present():
        session.registerService("ALAutonomousLife", Life())
    urls = [url for url in session.endpoints() if url.startswith("tcp://127.0.0.1:")]
    if not urls:
        sys.stderr.write("no local endpoint among %r\n" % (session.endpoints(),))
        sys.exit(1)
    sys.stdout.write("ready %s\n" % urls[0])
    sys.stdout.flush()
    app.run()


if __name__ == "__main__":
    main()
