"""`dynamic_graph.sot`: the packages of the Stack of Tasks (sot-core, sot-dynamic-pinocchio, ...)."""
