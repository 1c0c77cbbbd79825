"""``python -m segslip``: the same as the ``segslip`` script."""

from ._entry import main

main()
