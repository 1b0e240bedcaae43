"""FMI 1.0 and FMI 3.0 co-simulation instances behind the FMI 2.0 calls the master makes.

fmpy's ``FMU1Slave`` and ``FMU3Slave`` with the FMU2Slave method names the master uses
(``setupExperiment``, ``enterInitializationMode``, ``getFMUstate``, ``setReal``, ...),
so that :mod:`orchestrator.component` and :mod:`orchestrator.master` call every version
alike:

* FMI 1.0 (Co-Simulation 1.0, 3.3): start values are set before ``fmiInitializeSlave``,
  which takes the start and stop time; so ``enterInitializationMode`` initialises the
  slave (with what ``setupExperiment`` was given) and ``exitInitializationMode`` does
  nothing; inputs may be set after it, before the first ``fmiDoStep``. FMI 1.0 has no
  FMU state: ``getFMUstate`` is refused (the master checks ``canGetAndSetFMUstate``
  first, which fmpy reads as false).
* FMI 3.0 (3.1, 4.2): ``fmi3EnterInitializationMode`` takes tolerance, start and stop
  time (given to ``setupExperiment``); with ``eventModeUsed = false`` the instance is in
  step mode after ``fmi3ExitInitializationMode``. Values are accessed by the variable's
  FMI 3.0 type (:meth:`FmuInstance.getter`); ``setReal``/``getReal`` are Float64.
"""

from __future__ import annotations

import ctypes

from fmpy.fmi1 import FMICallException, FMU1Slave
from fmpy.fmi3 import FMU3Slave

_INITIALIZE_SLAVE = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_char,
                                     ctypes.c_double)


# fmpy picks the FMI functions to load by the class name's prefix (FMU1..., FMU3...)
class FMU1Adapter(FMU1Slave):
    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):
        self._experiment = (startTime, stopTime)

    def enterInitializationMode(self):
        """fmiInitializeSlave, called through a prototype of its own: fmpy 0.3.x declares it
        returning a string, so any status but OK (0, read as NULL) crashes the process."""
        start, stop = getattr(self, "_experiment", (0.0, None))
        initialize = _INITIALIZE_SLAVE((self.modelIdentifier + "_fmiInitializeSlave", self.dll))
        status = initialize(self.component, start, b"\x00" if stop is None else b"\x01",
                            0.0 if stop is None else stop)
        if status > 1:
            raise FMICallException("fmiInitializeSlave", status)

    def exitInitializationMode(self):
        pass

    def getFMUstate(self):
        raise NotImplementedError("FMI 1.0 has no FMU state (fmi2GetFMUstate)")


class FMU3Adapter(FMU3Slave):
    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):
        self._experiment = (tolerance, startTime, stopTime)

    def enterInitializationMode(self, tolerance=None, startTime=None, stopTime=None):
        given = getattr(self, "_experiment", (None, 0.0, None))
        super().enterInitializationMode(tolerance if tolerance is not None else given[0],
                                        startTime if startTime is not None else given[1],
                                        stopTime if stopTime is not None else given[2])

    def getReal(self, vr):
        return self.getFloat64(vr)

    def setReal(self, vr, values):
        self.setFloat64(vr, values)

    def getFMUstate(self):
        return self.getFMUState()

    def setFMUstate(self, state):
        self.setFMUState(state)

    def freeFMUstate(self, state):
        self.freeFMUState(state)

    def serializeFMUstate(self, state):
        return self.serializeFMUState(state)

    def deSerializeFMUstate(self, data, state=None):
        return self.deserializeFMUState(data, state)
