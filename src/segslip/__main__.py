"""``python -m segslip``: the same as the ``segslip`` script."""

from .cli import main

main()
