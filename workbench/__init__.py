"""The viser workbench and the command line."""
