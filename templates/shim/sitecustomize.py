# stsc simulate --run: before the script runs, the time module keeps the
# simulation's clock (time.sleep, time.time, time.monotonic,
# time.perf_counter), so that what the script does does not depend on how
# fast this machine is.
import _stsc_shim

_stsc_shim.install_clock()
