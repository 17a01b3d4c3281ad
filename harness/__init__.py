"""Verification harness: scenarios, truth plants, closed-loop runs, campaigns and checks."""
