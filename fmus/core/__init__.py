"""Pure-Python model core: parameters, signal layouts, plant, controller, mixer, trajectories.

No FMI imports here: the FMU slaves, the tests, the reference run and python-control all call
the same functions, ``f(t, x, u, params)``.
"""
