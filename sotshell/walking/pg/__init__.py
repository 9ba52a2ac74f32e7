"""The PatternGenerator entity, composed of parts: `entity` (its signals and commands), `commands` (`parsecmd`'s
sub-commands, the 2010 options), `frames` (the frames of its outputs), `legs` (the legs' IK of `legsref`),
`adjust` (the step adjustment's state) and `record` (the walk's figures for `--summary`)."""

from .commands import OPTIONS_2010, PARSECMD, STEPSEQ_HELP, arc_triples
from .entity import PatternGenerator

__all__ = ["PatternGenerator", "PARSECMD", "OPTIONS_2010", "STEPSEQ_HELP", "arc_triples"]
