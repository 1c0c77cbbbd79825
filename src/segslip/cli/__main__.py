"""``python -m segslip.cli``: the same as the ``segslip`` script."""

from ._app import main

main()
