"""``python -m flexarm`` runs the CLI."""

from .cli import run

run()
