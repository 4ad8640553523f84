"""CAN side of the protocol: CiA 402 state machine helpers, raw cyclic frames, DBC and EDS."""
