"""Small maths entities (constants, operators, selections, frame changes) of sot-core."""
