"""The force-based control of the paper's section IV (eq. 11-14): the 2010 entities of sot-dynamic / sot-core."""
