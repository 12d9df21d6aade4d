"""Observers of a run's samples: the protocol, the results recorder, the non-finite guard, progress.

The engine builds its own observers (recorder, guard, progress) and adds the ones a run's options
name (:mod:`~cosim.observe.protocol`); none of them steps anything.
"""

from .guard import FiniteGuard
from .progress import Progress, RunProgress
from .protocol import Observer, ObserverSpec
from .recorder import CsvRecorder, ResultsRecorder, read_csv, read_float_columns

__all__ = ["CsvRecorder", "FiniteGuard", "Observer", "ObserverSpec", "Progress", "ResultsRecorder", "RunProgress",
           "read_csv", "read_float_columns"]
