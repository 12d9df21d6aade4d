"""Packaging of the FMU slaves in :mod:`fmus` into FMI 2.0 co-simulation FMUs."""
