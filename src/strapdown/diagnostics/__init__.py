"""Sensor diagnostics of a redundant sensor block (thesis 3.4 end, conclusions; SPEC section 8)."""
