"""Simulation: the plants, the sensors and the closed loop (sensors -> law -> plant)."""
