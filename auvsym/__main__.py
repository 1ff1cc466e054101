"""``python -m auvsym`` is the ``auvsym`` command."""

import sys

from .cli import main

sys.exit(main())
