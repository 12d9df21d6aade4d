"""Packaging of the FMU slaves in :mod:`fmus` into FMI 2.0 and 3.0 co-simulation FMUs.

It imports nothing of :mod:`cosim`: the engine and the command line build on it, not the other way.
"""
