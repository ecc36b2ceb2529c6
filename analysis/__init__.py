"""Plots, statistics and reports that read result folders (never the simulator's state)."""
