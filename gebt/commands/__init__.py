"""One module per ``gebt`` subcommand.

Each module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``;
``gebt.cli`` finds them all, so adding a command touches no other file.
"""
