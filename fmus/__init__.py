"""Quadrotor FMI components: the pure-Python model core and the FMU slaves built on it."""
