"""``python -m cosim`` runs the ``quadfmu`` command line."""

import sys

from .cli import main

sys.exit(main())
