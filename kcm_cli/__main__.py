"""`python -m kcm_cli`: the `kcm` command."""
from kcm_cli.cli import main

main()
