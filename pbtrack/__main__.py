"""``python -m pbtrack`` runs the command-line interface."""

from pbtrack.cli import main

raise SystemExit(main())
