"""Truth plants. A plant sees only commands; the runner reads its state for sensors and records."""
