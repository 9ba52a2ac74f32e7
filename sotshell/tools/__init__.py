"""Tools of the graph: tracers, the sequencer, periodic calls, the web plot and writegraph."""
