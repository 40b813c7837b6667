"""A stand-in for NAOqi's ALMotion, for stsc's tests of generated scripts.

It checks every call the way ALMotion would need it (formats.md 3.1-3.4)
and records each call, accepted or not, as one entry of a JSON list in the
file named by $STSC_FAKE_NAOQI_LOG. Joint names and limits come from the
JSON object {"JointName": [lower, upper], ...} in $STSC_FAKE_NAOQI_LIMITS.
A refused call raises RuntimeError, as NAOqi's proxies do.

The robot's state comes from the environment too: the joint angles
getAngles measures ($STSC_FAKE_ANGLES, a JSON object of radians; motions
move them), whether breathing and the idle posture are on
($STSC_FAKE_BREATH, $STSC_FAKE_IDLE: "1" or "0", default "1"), what
ALAutonomousLife there is ($STSC_FAKE_LIFE: a JSON object of the
autonomous abilities' states, default both BackgroundMovement and
BasicAwareness on; "absent" for a NAOqi without the module, "old" for one
without autonomous abilities) and the feet's total weights
($STSC_FAKE_FOOT_WEIGHTS, a JSON list [left, right] in kg). For the runtime
controller of generated scripts: the motors' temperature status and
temperature ($STSC_FAKE_HOT, a JSON object {"LKneePitch": [2, 85.0]};
every other motor reads 0 and 40 C), the battery ($STSC_FAKE_BATTERY, 0..1,
default 1), the inertial unit's pitch and gyro ($STSC_FAKE_IMU, a JSON list
[AngleY, GyroscopeY]; by default the pitch of a torso over flat feet,
-(LAnklePitch + LKneePitch + LHipPitch), and a still gyro) and the joints'
measured positions (the angles above, which setAngles moves).

Time is simulated unless $STSC_FAKE_CLOCK is "real": importing the
stand-ins replaces time.sleep and time.time with a clock that sleeping
advances, so a controlled motion of seconds runs in milliseconds.

Runs under Python 2.7 and Python 3. Test code only: it moves no robot.
"""

import json
import math
import os
import threading

LOG_ENV = "STSC_FAKE_NAOQI_LOG"
LIMITS_ENV = "STSC_FAKE_NAOQI_LIMITS"
# Foot pressure readings ALMemory returns, one list per getListData call
# (JSON list of lists; the last one repeats); and how many times a posted
# motion reports itself running before it finishes.
FSR_ENV = "STSC_FAKE_FSR"
POLLS_ENV = "STSC_FAKE_MOTION_POLLS"
ANGLES_ENV = "STSC_FAKE_ANGLES"
BREATH_ENV = "STSC_FAKE_BREATH"
IDLE_ENV = "STSC_FAKE_IDLE"
LIFE_ENV = "STSC_FAKE_LIFE"
FEET_ENV = "STSC_FAKE_FOOT_WEIGHTS"
HOT_ENV = "STSC_FAKE_HOT"
BATTERY_ENV = "STSC_FAKE_BATTERY"
IMU_ENV = "STSC_FAKE_IMU"
CLOCK_ENV = "STSC_FAKE_CLOCK"

FSR_KEYS = ["Device/SubDeviceList/%s/FSR/%s/Sensor/Value" % (foot, place)
            for foot in ("LFoot", "RFoot") for place in ("FrontLeft", "FrontRight", "RearLeft", "RearRight")]
FEET_KEYS = ["Device/SubDeviceList/%s/FSR/TotalWeight/Sensor/Value" % foot for foot in ("LFoot", "RFoot")]
# Chains ALMotion's breathing and idle posture take.
BODY_PARTS = ("Body", "Legs", "Arms", "LArm", "RArm", "Head")
ABILITIES = ("AutonomousBlinking", "BackgroundMovement", "BasicAwareness", "ListeningMovement", "SpeakingMovement")

try:
    _INTEGERS = (int, long)  # noqa: F821 (Python 2)
    _STRINGS = (str, unicode)  # noqa: F821 (Python 2)
except NameError:
    _INTEGERS = (int,)
    _STRINGS = (str,)

# Slack for numbers printed with 6 significant digits or 5 decimals.
_EPS = 1e-5

# The robot's state: the last stiffness commanded per joint (0 at start:
# a robot sitting relaxed on its chair), the measured angles, and the
# breathing and idle posture switches.
_stiffness = {}
_angles = {}
_switches = {}


def _state():
    if not _switches:
        _angles.update(json.loads(os.environ.get(ANGLES_ENV, "{}")))
        _switches["breath"] = os.environ.get(BREATH_ENV, "1") == "1"
        _switches["idle"] = os.environ.get(IDLE_ENV, "1") == "1"
    return _switches

_CHAINS = {
    "Head": ["HeadYaw", "HeadPitch"],
    "LArm": ["LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw", "LHand"],
    "RArm": ["RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw", "RHand"],
    "LLeg": ["LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll"],
    "RLeg": ["RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll"],
}
_CHAINS["Body"] = sum((_CHAINS[c] for c in ["Head", "LArm", "LLeg", "RLeg", "RArm"]), [])


# Services behind a real qi session run calls on several threads.
_log_lock = threading.Lock()

if os.environ.get(CLOCK_ENV) != "real":
    import time as _time

    _clock = [1.0e9]

    def _sleep(seconds):
        _clock[0] += max(0.0, float(seconds))

    def _now():
        return _clock[0]

    _time.sleep = _sleep
    _time.time = _now


def log(entry):
    """Appends one entry to the JSON log."""
    path = os.environ.get(LOG_ENV)
    if not path:
        return
    with _log_lock:
        try:
            with open(path) as f:
                entries = json.load(f)
        except (IOError, OSError, ValueError):
            entries = []
        entries.append(entry)
        with open(path + ".tmp", "w") as f:
            json.dump(entries, f)
        os.rename(path + ".tmp", path)


def refuse(entry, message):
    entry["error"] = message
    log(entry)
    raise RuntimeError("ALMotion (stand-in): " + message)


def limits():
    path = os.environ.get(LIMITS_ENV)
    if not path:
        raise RuntimeError("ALMotion (stand-in): $%s is not set" % LIMITS_ENV)
    with open(path) as f:
        return json.load(f)


def _is_number(x):
    if isinstance(x, bool) or not isinstance(x, _INTEGERS + (float,)):
        return False
    return not (math.isinf(x) or math.isnan(x))


def _joint_names(names, entry, allow_chains):
    known = limits()
    if isinstance(names, _STRINGS):
        names = [names]
    if not isinstance(names, (list, tuple)) or not names:
        refuse(entry, "names must be a non-empty list of joint names, got %r" % (names,))
    out = []
    for name in names:
        if not isinstance(name, _STRINGS):
            refuse(entry, "joint name %r is not a string" % (name,))
        if allow_chains and name in _CHAINS:
            out.extend(_CHAINS[name])
        elif name in known:
            out.append(name)
        else:
            refuse(entry, "unknown joint name %r" % (name,))
    if len(set(out)) != len(out):
        refuse(entry, "a joint is named twice in %r" % (names,))
    return out


def _times(name, times, entry):
    if not isinstance(times, (list, tuple)) or not times:
        refuse(entry, "%s: times must be a non-empty list, got %r" % (name, times))
    previous = 0.0
    for i, t in enumerate(times):
        if not _is_number(t):
            refuse(entry, "%s: times[%d] = %r is not a finite number" % (name, i, t))
        if t <= previous:
            refuse(entry, "%s: times[%d] = %r is not after %r; times must be > 0 and strictly increasing"
                   % (name, i, t, previous))
        previous = t
    return list(times)


def _check_value(name, i, value, entry):
    if not _is_number(value):
        refuse(entry, "%s: key %d value %r is not a finite number" % (name, i, value))
    lower, upper = limits()[name]
    if value < lower - 1e-6 or value > upper + 1e-6:
        refuse(entry, "%s: key %d value %r is outside the joint limits [%r, %r]" % (name, i, value, lower, upper))


def _check_stiff(names, entry):
    for name in names:
        if _stiffness.get(name, 0.0) <= 0.0:
            refuse(entry, "%s has stiffness 0: set the stiffness before moving it" % name)


class FakeMotion(object):
    """The calls of ALMotion that stsc's scripts make."""

    def stiffnessInterpolation(self, names, stiffnessLists, timeLists):
        entry = {"call": "stiffnessInterpolation", "names": names, "stiffness": stiffnessLists, "times": timeLists}
        joints = _joint_names(names, entry, allow_chains=True)
        targets = stiffnessLists if isinstance(stiffnessLists, (list, tuple)) else [stiffnessLists] * len(joints)
        durations = timeLists if isinstance(timeLists, (list, tuple)) else [timeLists] * len(joints)
        if len(targets) != len(joints) or len(durations) != len(joints):
            refuse(entry, "stiffness and time lists must have one entry per joint")
        for joint, target, duration in zip(joints, targets, durations):
            if isinstance(target, (list, tuple)):
                target = target[-1] if target else None
            if isinstance(duration, (list, tuple)):
                duration = duration[-1] if duration else None
            if not _is_number(target) or not 0.0 <= target <= 1.0:
                refuse(entry, "%s: stiffness %r is not in 0..1" % (joint, target))
            if not _is_number(duration) or duration <= 0.0:
                refuse(entry, "%s: stiffness ramp time %r must be > 0" % (joint, duration))
            _stiffness[joint] = float(target)
        log(entry)

    def angleInterpolationBezier(self, jointNames, times, controlPoints, _async=False):
        if _async:
            self.angleInterpolationBezier(jointNames, times, controlPoints)
            return FakeFuture(_post_task("angleInterpolationBezier"))
        entry = {"call": "angleInterpolationBezier", "names": jointNames, "times": times, "keys": controlPoints}
        names = _joint_names(jointNames, entry, allow_chains=False)
        if not isinstance(times, (list, tuple)) or not isinstance(controlPoints, (list, tuple)):
            refuse(entry, "times and keys must be lists")
        if not len(names) == len(times) == len(controlPoints):
            refuse(entry, "len(names) = %d, len(times) = %d, len(keys) = %d; they must be equal"
                   % (len(names), len(times), len(controlPoints)))
        for name, joint_times, keys in zip(names, times, controlPoints):
            joint_times = _times(name, joint_times, entry)
            if not isinstance(keys, (list, tuple)) or len(keys) != len(joint_times):
                refuse(entry, "%s: %d times but keys %r" % (name, len(joint_times), keys))
            for i, key in enumerate(keys):
                if not isinstance(key, (list, tuple)) or len(key) != 3:
                    refuse(entry, "%s: key %d is %r; expected [value, handle, handle]" % (name, i, key))
                _check_value(name, i, key[0], entry)
                for side in (1, 2):
                    handle = key[side]
                    if not isinstance(handle, (list, tuple)) or len(handle) != 3:
                        refuse(entry, "%s: key %d handle %r; expected [type, dt, dv]" % (name, i, handle))
                    code = handle[0]
                    if not isinstance(code, _INTEGERS) or isinstance(code, bool) or code not in (0, 1, 2, 3):
                        refuse(entry, "%s: key %d handle type %r; expected 0, 1, 2 or 3" % (name, i, code))
                    if not _is_number(handle[1]) or not _is_number(handle[2]):
                        refuse(entry, "%s: key %d handle %r has a non-finite offset" % (name, i, handle))
            # The time axis of every segment must stay monotonic.
            for i in range(len(keys)):
                before = joint_times[i] - (joint_times[i - 1] if i > 0 else 0.0)
                left, right = keys[i][1][1], keys[i][2][1]
                if left > _EPS or left < -before - _EPS * max(1.0, before):
                    refuse(entry, "%s: key %d left handle dt %r is outside [-%r, 0]" % (name, i, left, before))
                if right < -_EPS:
                    refuse(entry, "%s: key %d right handle dt %r is negative" % (name, i, right))
                if i + 1 < len(keys):
                    d = joint_times[i + 1] - joint_times[i]
                    if right - keys[i + 1][1][1] > d + _EPS * max(1.0, d):
                        refuse(entry, "%s: handles of keys %d and %d overlap in a %r s segment" % (name, i, i + 1, d))
        _check_stiff(names, entry)
        _state()
        for name, keys in zip(names, controlPoints):
            _angles[name] = keys[-1][0]
        log(entry)

    def angleInterpolation(self, names, angleLists, timeLists, isAbsolute, _async=False):
        if _async:
            self.angleInterpolation(names, angleLists, timeLists, isAbsolute)
            return FakeFuture(_post_task("angleInterpolation"))
        entry = {"call": "angleInterpolation", "names": names, "angles": angleLists, "times": timeLists,
                 "absolute": isAbsolute}
        joints = _joint_names(names, entry, allow_chains=False)
        if not isinstance(isAbsolute, bool):
            refuse(entry, "isAbsolute must be a bool, got %r" % (isAbsolute,))
        if not isinstance(angleLists, (list, tuple)) or not isinstance(timeLists, (list, tuple)):
            refuse(entry, "angle and time lists must be lists")
        if not len(joints) == len(angleLists) == len(timeLists):
            refuse(entry, "len(names) = %d, len(angles) = %d, len(times) = %d; they must be equal"
                   % (len(joints), len(angleLists), len(timeLists)))
        for name, angles, joint_times in zip(joints, angleLists, timeLists):
            joint_times = _times(name, joint_times, entry)
            if not isinstance(angles, (list, tuple)) or len(angles) != len(joint_times):
                refuse(entry, "%s: %d times but angles %r" % (name, len(joint_times), angles))
            for i, angle in enumerate(angles):
                if isAbsolute:
                    _check_value(name, i, angle, entry)
                elif not _is_number(angle):
                    refuse(entry, "%s: angle %d is %r" % (name, i, angle))
        _check_stiff(joints, entry)
        _state()
        for name, angles in zip(joints, angleLists):
            _angles[name] = angles[-1] if isAbsolute else _angles.get(name, 0.0) + sum(angles)
        log(entry)

    def getAngles(self, names, useSensors):
        entry = {"call": "getAngles", "names": names, "sensors": useSensors}
        joints = _joint_names(names, entry, allow_chains=True)
        if not isinstance(useSensors, bool):
            refuse(entry, "useSensors must be a bool, got %r" % (useSensors,))
        _state()
        missing = [j for j in joints if j not in _angles]
        if missing:
            refuse(entry, "no angle for %s: set $%s" % (", ".join(missing), ANGLES_ENV))
        entry["angles"] = [_angles[j] for j in joints]
        log(entry)
        return list(entry["angles"])

    def _switch(self, call, which, chain, enabled=None):
        entry = {"call": call, "chain": chain}
        if chain not in BODY_PARTS:
            refuse(entry, "chain %r; expected one of %s" % (chain, ", ".join(BODY_PARTS)))
        if chain != "Body":
            refuse(entry, "the stand-in only models the whole body's %s" % which)
        state = _state()
        if enabled is None:
            entry["enabled"] = state[which]
        else:
            if not isinstance(enabled, bool):
                refuse(entry, "enabled must be a bool, got %r" % (enabled,))
            entry["enabled"] = state[which] = enabled
        log(entry)
        return entry["enabled"]

    def getBreathEnabled(self, pChain):
        return self._switch("getBreathEnabled", "breath", pChain)

    def setBreathEnabled(self, pChain, pIsEnabled):
        self._switch("setBreathEnabled", "breath", pChain, pIsEnabled)

    def getIdlePostureEnabled(self, pChain):
        return self._switch("getIdlePostureEnabled", "idle", pChain)

    def setIdlePostureEnabled(self, pChain, pIsEnabled):
        self._switch("setIdlePostureEnabled", "idle", pChain, pIsEnabled)

    # Non-blocking calls and what the monitor of generated scripts uses.

    @property
    def post(self):
        return _Post(self)

    def isRunning(self, task):
        entry = {"call": "isRunning", "task": task}
        if task not in _tasks:
            refuse(entry, "no task %r was posted" % (task,))
        _tasks[task] -= 1
        entry["running"] = _tasks[task] >= 0
        log(entry)
        return entry["running"]

    def killTasksUsingResources(self, names):
        entry = {"call": "killTasksUsingResources", "names": names}
        _joint_names(names, entry, allow_chains=True)
        for task in _tasks:
            _tasks[task] = -1
        log(entry)

    def setAngles(self, names, angles, fractionMaxSpeed):
        entry = {"call": "setAngles", "joints": len(names) if isinstance(names, (list, tuple)) else 1}
        joints = _joint_names(names, entry, allow_chains=False)
        if not isinstance(angles, (list, tuple)) or len(angles) != len(joints):
            refuse(entry, "%d names but angles %r" % (len(joints), angles))
        if not _is_number(fractionMaxSpeed) or not 0.0 < fractionMaxSpeed <= 1.0:
            refuse(entry, "fractionMaxSpeed %r is not in (0, 1]" % (fractionMaxSpeed,))
        for i, (name, angle) in enumerate(zip(joints, angles)):
            _check_value(name, i, angle, entry)
        _check_stiff(joints, entry)
        _state()
        for name, angle in zip(joints, angles):
            _angles[name] = angle
        _count("setAngles", entry)

    def changeAngles(self, names, changes, fractionMaxSpeed):
        entry = {"call": "changeAngles", "names": names, "changes": changes, "fraction": fractionMaxSpeed}
        joints = _joint_names(names, entry, allow_chains=False)
        if not isinstance(changes, (list, tuple)) or len(changes) != len(joints):
            refuse(entry, "one change per joint is needed, got %r" % (changes,))
        for joint, change in zip(joints, changes):
            if not _is_number(change):
                refuse(entry, "%s: change %r is not a finite number" % (joint, change))
        if not _is_number(fractionMaxSpeed) or not 0.0 < fractionMaxSpeed <= 1.0:
            refuse(entry, "fractionMaxSpeed %r is not in (0, 1]" % (fractionMaxSpeed,))
        _check_stiff(joints, entry)
        log(entry)

    def __getattr__(self, method):
        entry = {"call": method}
        refuse(entry, "the stand-in does not implement ALMotion.%s" % method)


# Posted tasks: id -> polls left before the task reports it has finished.
_tasks = {}


def _post_task(call):
    task = len(_tasks) + 1
    _tasks[task] = int(os.environ.get(POLLS_ENV, "3"))
    return task


class _Post(object):
    """ALMotion's `post` proxy: the same checks, then a task id."""

    def __init__(self, motion):
        self._motion = motion

    def angleInterpolationBezier(self, jointNames, times, controlPoints):
        self._motion.angleInterpolationBezier(jointNames, times, controlPoints)
        return _post_task("angleInterpolationBezier")

    def angleInterpolation(self, names, angleLists, timeLists, isAbsolute):
        self._motion.angleInterpolation(names, angleLists, timeLists, isAbsolute)
        return _post_task("angleInterpolation")


class FakeFuture(object):
    """A qi future of a posted task."""

    def __init__(self, task):
        self._task = task

    def isFinished(self):
        entry = {"call": "isFinished", "task": self._task}
        _tasks[self._task] -= 1
        entry["finished"] = _tasks[self._task] < 0
        log(entry)
        return entry["finished"]


# Calls made once per control cycle are counted, not logged one by one: the
# first is logged with "count": 1 and its entry's count goes up.
_counted = {}


def _count(call, entry):
    if call in _counted:
        _counted[call]["count"] += 1
        with _log_lock:
            path = os.environ.get(LOG_ENV)
            if path:
                try:
                    with open(path) as f:
                        entries = json.load(f)
                except (IOError, OSError, ValueError):
                    entries = []
                for e in entries:
                    if e.get("call") == call and "count" in e:
                        e["count"] = _counted[call]["count"]
                with open(path + ".tmp", "w") as f:
                    json.dump(entries, f)
                os.rename(path + ".tmp", path)
        return
    entry["count"] = 1
    _counted[call] = entry
    log(entry)


def _memory_value(key, entry):
    """What ALMemory holds at `key`, for the keys of the runtime controller."""
    parts = key.split("/")
    if key == "Device/SubDeviceList/Battery/Charge/Sensor/Value":
        return float(os.environ.get(BATTERY_ENV, "1.0"))
    if key in FSR_KEYS:
        script = json.loads(os.environ.get(FSR_ENV, "[[0.6, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6]]"))
        return script[-1][FSR_KEYS.index(key)]
    imu = json.loads(os.environ.get(IMU_ENV, "null"))
    if key == "Device/SubDeviceList/InertialSensor/AngleY/Sensor/Value":
        if imu is None:
            _state()
            return -sum(_angles.get(j, 0.0) for j in ("LAnklePitch", "LKneePitch", "LHipPitch"))
        return imu[0]
    if key == "Device/SubDeviceList/InertialSensor/GyroscopeY/Sensor/Value":
        return 0.0 if imu is None else imu[1]
    if len(parts) == 6 and parts[:2] == ["Device", "SubDeviceList"] and parts[2] in limits():
        joint = parts[2]
        hot = json.loads(os.environ.get(HOT_ENV, "{}")).get(joint, [0, 40.0])
        if parts[3:] == ["Temperature", "Sensor", "Status"]:
            return hot[0]
        if parts[3:] == ["Temperature", "Sensor", "Value"]:
            return hot[1]
        if parts[3:] == ["Position", "Sensor", "Value"]:
            _state()
            if joint not in _angles:
                refuse(entry, "no angle for %s: set $%s" % (joint, ANGLES_ENV))
            return _angles[joint]
    refuse(entry, "the stand-in does not know the ALMemory key %r" % (key,))


class FakeMemory(object):
    """ALMemory with scripted foot pressure readings."""

    def __init__(self):
        self._calls = 0

    def getListData(self, keys):
        entry = {"call": "getListData", "keys": keys}
        if "Device/SubDeviceList/InertialSensor/AngleY/Sensor/Value" in keys:
            # The runtime controller's reading of every cycle.
            values = [_memory_value(k, entry) for k in keys]
            _count("getListData", {"call": "getListData", "controller": True})
            return values
        if any(k.endswith("/Temperature/Sensor/Status") for k in keys):
            values = [_memory_value(k, entry) for k in keys]
            entry["values"] = values
            log(entry)
            return values
        if list(keys) == FEET_KEYS:
            if FEET_ENV not in os.environ:
                refuse(entry, "no foot weights: set $%s" % FEET_ENV)
            values = json.loads(os.environ[FEET_ENV])
        elif list(keys) == FSR_KEYS:
            script = json.loads(os.environ.get(FSR_ENV, "[[0, 0, 0, 0, 0, 0, 0, 0]]"))
            values = script[min(self._calls, len(script) - 1)]
            self._calls += 1
        else:
            refuse(entry, "the stand-in only knows the eight FSR keys and the two total weights, in order; got %r"
                   % (keys,))
        entry["values"] = values
        log(entry)
        return list(values)

    def __getattr__(self, method):
        entry = {"call": method}
        refuse(entry, "the stand-in does not implement ALMemory.%s" % method)


def life_present():
    """False when $STSC_FAKE_LIFE says the robot has no ALAutonomousLife."""
    return os.environ.get(LIFE_ENV) != "absent"


class FakeLife(object):
    """ALAutonomousLife's autonomous abilities."""

    def __init__(self):
        setting = os.environ.get(LIFE_ENV, "")
        self._old = setting == "old"
        self._abilities = {"BackgroundMovement": True, "BasicAwareness": True}
        if setting not in ("", "old", "absent"):
            self._abilities = json.loads(setting)

    def _ability(self, call, name, enabled=None):
        entry = {"call": call, "ability": name}
        if self._old:
            refuse(entry, "this NAOqi has no autonomous abilities")
        if name not in ABILITIES:
            refuse(entry, "unknown autonomous ability %r" % (name,))
        if enabled is None:
            entry["enabled"] = self._abilities.get(name, False)
        else:
            if not isinstance(enabled, bool):
                refuse(entry, "enabled must be a bool, got %r" % (enabled,))
            entry["enabled"] = self._abilities[name] = enabled
        log(entry)
        return entry["enabled"]

    def getAutonomousAbilityEnabled(self, autonomousAbility):
        return self._ability("getAutonomousAbilityEnabled", autonomousAbility)

    def setAutonomousAbilityEnabled(self, autonomousAbility, enabled):
        self._ability("setAutonomousAbilityEnabled", autonomousAbility, enabled)

    def __getattr__(self, method):
        entry = {"call": method}
        refuse(entry, "the stand-in does not implement ALAutonomousLife.%s" % method)
