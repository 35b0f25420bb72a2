"""``python -m wheelshimmy``: the command line of `wheelshimmy.cli`."""
from .cli import main

raise SystemExit(main())
