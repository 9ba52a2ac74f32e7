"""`dynamic_graph.sot.pyrene`: sot-talos's Pyrene (the LAAS Talos)."""
