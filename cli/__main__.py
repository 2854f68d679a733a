"""``python -m cli``: the ``coroflow`` command line."""

from cli.main import main

main()
