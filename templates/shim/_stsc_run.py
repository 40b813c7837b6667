# stsc simulate --run: runs the script named first on the command line as
# Python runs a script (as __main__, its folder first on sys.path, the rest
# of the command line its sys.argv), on the simulation's clock, with stsc's
# naoqi and qi modules first on the path. Python 2.7 and 3.
#
# Choregraphe's Python exports end in a Python 2 footer (`except
# BaseException, err:` and `print err`). Under Python 3 a Choregraphe export
# that fails to compile only for those two forms runs with them read as
# Python 3 (`except BaseException as err:`, `print(err)`), and the report
# says so; nothing else of the script is changed.
import os
import re
import sys
import traceback
import types

import _stsc_shim

_EXCEPT = re.compile(r"^(\s*)except\s+(.+?)\s*,\s*([A-Za-z_][A-Za-z0-9_]*)\s*:(.*)$")
_PRINT = re.compile(r"^(\s*)print\s+([^\s(=#].*?)\s*;?\s*$")


def _python3_footer(source):
    """The source with Python 2's `except X, e:` and `print x` lines read as
    Python 3, and how many lines changed."""
    lines = source.split("\n")
    changed = 0
    for i, line in enumerate(lines):
        m = _EXCEPT.match(line)
        if m:
            lines[i] = "%sexcept %s as %s:%s" % m.groups()
            changed += 1
            continue
        m = _PRINT.match(line)
        if m and "#" not in m.group(2) and not m.group(2).startswith(">>"):
            lines[i] = "%sprint(%s)" % m.groups()
            changed += 1
    return "\n".join(lines), changed


def _compile(path):
    with open(path, "rb") as f:
        data = f.read()
    try:
        return compile(data, path, "exec", dont_inherit=True)
    except SyntaxError:
        if sys.version_info[0] < 3:
            raise
        error = sys.exc_info()[1]
    text = data.decode("utf-8", "replace")
    if not text.lstrip("\ufeff \t\r\n").startswith("# Choregraphe"):
        raise error
    fixed, changed = _python3_footer(text)
    try:
        code = compile(fixed, path, "exec", dont_inherit=True)
    except SyntaxError:
        raise error
    _stsc_shim.note(
        "`%s` is Python 2 (Choregraphe's footer): %d line(s) ran read as Python 3 (`except X, e:` as "
        "`except X as e:`, `print x` as `print(x)`); `STSC_PYTHON` may name a Python 2.7 instead"
        % (os.path.basename(path), changed))
    return code


def main():
    if len(sys.argv) < 2:
        sys.stderr.write("usage: _stsc_run.py SCRIPT [ARGS...]\n")
        sys.exit(2)
    path = sys.argv[1]
    _stsc_shim.install_clock()
    _stsc_shim.link()
    try:
        code = _compile(path)
    except SyntaxError:
        traceback.print_exception(*sys.exc_info()[:2] + (None,))
        sys.exit(1)
    except (IOError, OSError) as err:
        sys.stderr.write("cannot open %s: %s\n" % (path, err))
        sys.exit(2)
    sys.argv = sys.argv[1:]
    sys.path[0] = os.path.dirname(os.path.abspath(path))
    module = types.ModuleType("__main__")
    module.__file__ = path
    module.__builtins__ = __builtins__
    sys.modules["__main__"] = module
    try:
        exec(code, module.__dict__)
    except SystemExit:
        raise
    except BaseException:
        kind, value, tb = sys.exc_info()
        _print_traceback(kind, value, tb.tb_next)
        sys.exit(1)


def _print_traceback(kind, value, tb):
    """The traceback as Python prints it, without the shim's own frames."""
    here = os.path.dirname(os.path.abspath(__file__))

    def ours(frame):
        return os.path.dirname(os.path.abspath(frame[0])) == here

    if hasattr(traceback, "TracebackException"):
        report = traceback.TracebackException(kind, value, tb)
        pending = [report]
        while pending:
            r = pending.pop()
            r.stack[:] = [f for f in r.stack if not ours(f)]
            pending.extend(x for x in (r.__cause__, r.__context__) if x is not None)
        sys.stderr.write("".join(report.format()))
    else:
        frames = [f for f in traceback.extract_tb(tb) if not ours(f)]
        sys.stderr.write("Traceback (most recent call last):\n")
        sys.stderr.write("".join(traceback.format_list(frames)))
        sys.stderr.write("".join(traceback.format_exception_only(kind, value)))


main()
