"""The interpreter, its builtins, the interactive prompt and the command line."""
