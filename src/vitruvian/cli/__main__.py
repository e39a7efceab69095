"""``python -m vitruvian.cli`` runs the command line."""

from vitruvian.cli import main

main()
