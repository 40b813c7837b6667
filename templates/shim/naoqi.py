# stsc's `naoqi` module (`stsc simulate --run`): ALProxy talks to stsc's
# simulated NAO instead of a robot. The address and port given are
# accepted and not used. Python 2.7 and 3.
import _stsc_shim


class _Post(object):
    """proxy.post.method(...): starts the call and returns its task id."""

    def __init__(self, name):
        self._name = name

    def __getattr__(self, method):
        if method.startswith("__"):
            raise AttributeError(method)
        name = self._name

        def post(*args):
            task, _ = _stsc_shim.call(name, method, args, post=True)
            return task

        post.__name__ = method
        return post


class ALProxy(object):
    """A proxy to a service of the simulated NAO (RuntimeError for a
    service it does not have)."""

    def __init__(self, name, ip=None, port=None):
        self._name = name
        self._methods = _stsc_shim.service(name)
        self.post = _Post(name)

    def __getattr__(self, method):
        if method.startswith("__") or method in ("_name", "_methods", "post"):
            raise AttributeError(method)
        name = self._name

        def call(*args):
            return _stsc_shim.call(name, method, args)

        call.__name__ = method
        return call

    def getMethodList(self):
        return list(self._methods)

    def __repr__(self):
        return "<stsc simulated NAO proxy to %s>" % self._name


class ALBroker(object):
    """Accepted for scripts that make one; the simulated NAO needs none."""

    def __init__(self, name=None, ip=None, port=None, parent_ip=None, parent_port=None):
        self.name = name

    def shutdown(self):
        pass

    def getName(self):
        return self.name


class ALModule(object):
    """A script's own module: it can be made, but the simulated NAO sends it
    no events (`ALMemory.subscribeToEvent` is not simulated)."""

    def __init__(self, name):
        self._name = name

    def getName(self):
        return self._name
