"""Simulation: base excitation signals, time-domain responses, synthetic raw logs.

* :mod:`~seatfit.simulate.signals`: random (flat band, target rms) and swept-sine base
  motion with consistent displacement, velocity and acceleration.
* :mod:`~seatfit.simulate.state_space`: exact (first-order hold) discretisation and a
  vectorised recursion.
* :mod:`~seatfit.simulate.response`: the response of any model (linear exactly; springs
  with ``kn`` by a fixed-step scheme).
* :mod:`~seatfit.simulate.instruments`: what an IMU and a force plate record (the
  simulate stage, ``seatfit.stages.simulate``, writes them as raw CSV logs with a
  study config).
"""

from seatfit.simulate.signals import BaseMotion, SimulationError, random_excitation, sine_sweep
from seatfit.simulate.response import Response, simulate

__all__ = ["BaseMotion", "Response", "SimulationError", "random_excitation", "simulate",
           "sine_sweep"]
