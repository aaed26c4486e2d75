"""Scripts that redraw the seed paper's figures; each only draws numbers computed in ``analysis``."""
