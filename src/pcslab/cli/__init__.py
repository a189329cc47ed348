"""Command line: one subcommand per study, each a small module with ``add_arguments`` and ``run``."""
