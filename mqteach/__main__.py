"""``python -m mqteach``: the ``mqteach`` command (:mod:`mqteach.cli`)."""

from .cli import main

raise SystemExit(main())
