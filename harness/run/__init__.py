"""Running scenarios: one scenario's run, campaigns, executors, the manifest, preflight, cases."""
