"""Linear analysis of any co-simulation FMU, whatever made it: :mod:`~cosim.analysis.fmu_linear` linearises an FMU
through its FMI interface (by the project's ``<state>_start`` / ``der_<state>`` convention, or by identification
from impulse responses for any FMU that saves its state), :mod:`~cosim.analysis.jacobians` the central
differences both it and the quadrotor's own models use. The quadrotor's python-control models are
:mod:`cosim.quadrotor.linear`."""
