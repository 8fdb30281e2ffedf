"""``python -m vesselmpc`` runs the command-line interface."""

from vesselmpc.cli import entry

raise SystemExit(entry())
