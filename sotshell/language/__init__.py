"""The SoT script language: grammar, parser and value literals (no graph, no robotics)."""
