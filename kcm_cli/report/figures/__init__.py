"""Pictures: scenes (a configuration and its self-stress) and traced C-spaces, drawn with
matplotlib into PNG or SVG. Everything drawn was computed before (`kcm_cli.numeric`)."""
