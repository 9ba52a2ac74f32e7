"""`PatternGenerator` (`pg`, paper III-B.8): the entity is :mod:`sotshell.walking.pg`'s; this module keeps the name
the entity library loads it by (``sotshell.walking.pattern_generator:PatternGenerator``)."""

from .pg import OPTIONS_2010, PARSECMD, STEPSEQ_HELP, PatternGenerator, arc_triples

__all__ = ["PatternGenerator", "PARSECMD", "OPTIONS_2010", "STEPSEQ_HELP", "arc_triples"]
