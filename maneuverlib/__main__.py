"""Entry point for `python -m maneuverlib`."""
import sys

from .cli import main

sys.exit(main())
