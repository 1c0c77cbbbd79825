"""``python -m segslip.cli``: the same as the ``segslip`` script."""

from .._entry import main

main()
