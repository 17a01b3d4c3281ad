"""The results contract: run rows, verdicts, the gate, statistics, provenance, atomic writes."""
