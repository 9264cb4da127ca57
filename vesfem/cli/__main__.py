"""``python -m vesfem.cli``: the ``vesfem`` command."""
from vesfem.cli import main

main()
