"""The subcommands of `kcm`, one module per group; `cli.py` registers them."""
