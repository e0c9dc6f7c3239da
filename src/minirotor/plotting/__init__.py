"""Plotting: matplotlib only here; every function takes ax=None and returns the figure."""
