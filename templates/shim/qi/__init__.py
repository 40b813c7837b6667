# stsc's `qi` module (`stsc simulate --run`): a qi.Session whose services
# are stsc's simulated NAO. `session.connect(url)` accepts any URL; calls
# with `_async=True` (or Python 2's `async=True`) return a Future. Python
# 2.7 and 3.
import _stsc_shim

__version__ = "stsc"


class FutureState(object):
    None_ = 0
    Running = 1
    Canceled = 2
    FinishedWithError = 3
    FinishedWithValue = 4


class FutureTimeout(object):
    None_ = 0
    Infinite = 0x7FFFFFFF


setattr(FutureState, "None", 0)
setattr(FutureTimeout, "None", 0)


class Future(object):
    """The result of a call with `_async=True`: the task's id on the
    simulated NAO (None for a call that is not a task) and its value."""

    def __init__(self, service, task, value):
        self._service = service
        self._task = task
        self._value = value
        self._canceled = False

    def isRunning(self):
        return not self.isFinished()

    def isFinished(self):
        if self._task is None or self._canceled:
            return True
        return not _stsc_shim.call(self._service, "isRunning", [self._task])

    def wait(self, timeout=FutureTimeout.Infinite):
        """Waits up to `timeout` ms of simulated time; the state then."""
        if self._task is not None and not self._canceled and timeout != 0:
            # stsc's wait: 0 ms is no timeout.
            ms = 0 if timeout < 0 or timeout >= FutureTimeout.Infinite else max(1, int(timeout))
            _stsc_shim.call(self._service, "wait", [self._task, ms])
        if self._canceled:
            return FutureState.Canceled
        return FutureState.FinishedWithValue if self.isFinished() else FutureState.Running

    def value(self, timeout=FutureTimeout.Infinite):
        if self.wait(timeout) == FutureState.Running:
            raise RuntimeError("Future timeout")
        if self._canceled:
            raise RuntimeError("Future canceled")
        return self._value

    def hasValue(self, timeout=FutureTimeout.Infinite):
        return self.wait(timeout) == FutureState.FinishedWithValue

    def hasError(self, timeout=FutureTimeout.Infinite):
        self.wait(timeout)
        return False

    def error(self, timeout=FutureTimeout.Infinite):
        return ""

    def isCanceled(self):
        return self._canceled

    def cancel(self):
        if self._task is not None and not self.isFinished():
            _stsc_shim.call(self._service, "stop", [self._task])
            self._canceled = True

    def isCancelable(self):
        return True

    def addCallback(self, callback):
        raise RuntimeError("stsc's simulated NAO has no `qi.Future.addCallback` (wait for the future instead)")

    def then(self, callback):
        raise RuntimeError("stsc's simulated NAO has no `qi.Future.then` (wait for the future instead)")

    andThen = then


class _Method(object):
    def __init__(self, service, method):
        self._service = service
        self._method = method

    def __call__(self, *args, **kwargs):
        run_async = kwargs.pop("_async", False) or kwargs.pop("async", False)
        if kwargs:
            raise TypeError("%s.%s takes no keyword arguments but _async (got %s)"
                            % (self._service, self._method, ", ".join(sorted(kwargs))))
        if run_async:
            task, value = _stsc_shim.call(self._service, self._method, args, post=True)
            return Future(self._service, task, value)
        return _stsc_shim.call(self._service, self._method, args)


class _Service(object):
    def __init__(self, name, methods):
        self._name = name
        self._methods = methods

    def __getattr__(self, method):
        if method.startswith("__") or method in ("_name", "_methods"):
            raise AttributeError(method)
        return _Method(self._name, method)

    def __repr__(self):
        return "<stsc simulated NAO service %s>" % self._name


class Session(object):
    def __init__(self, *args, **kwargs):
        self._url = None

    def connect(self, url=None):
        self._url = url
        _stsc_shim.link()
        return None

    def isConnected(self):
        return self._url is not None

    def url(self):
        return self._url

    def service(self, name, *args, **kwargs):
        """The service `name` (RuntimeError for one the simulated NAO does
        not have)."""
        return _Service(name, _stsc_shim.service(name))

    def services(self):
        return [{"name": name} for name in ("ALMotion", "ALMemory", "ALAutonomousLife", "ALTextToSpeech", "ALBattery")]

    def close(self):
        self._url = None

    def waitForService(self, name, timeout=None):
        _stsc_shim.service(name)


class Application(object):
    """qi.Application(sys.argv, url=...): `start()` connects its session
    to the simulated NAO; `run()` waits (in simulated time) until `stop()`."""

    def __init__(self, args=None, url=None, **kwargs):
        self.session = Session()
        self._url = url or "tcp://127.0.0.1:9559"
        self._stopped = False

    def start(self):
        self.session.connect(self._url)

    def run(self):
        import time
        while not self._stopped:
            time.sleep(0.1)

    def stop(self):
        self._stopped = True


def __getattr__(name):
    raise AttributeError("stsc's qi module has no `qi.%s`" % name)
