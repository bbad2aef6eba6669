"""Initial alignment of a strapdown INS (thesis 2.4; SPEC section 3)."""
