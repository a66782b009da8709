"""``python -m pvtexmap``: the command line."""

from .cli import main

main()
