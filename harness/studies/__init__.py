"""Studies built on runs and campaigns (rare-event estimation in rare_events.py)."""
