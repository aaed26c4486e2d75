"""Robot models used by zmpbench."""
