"""``python -m vitruvian`` runs the command line."""

from vitruvian.cli import main

main()
