"""Verification studies on the campaign engine: margin, falsification, sensitivity, rare events."""
