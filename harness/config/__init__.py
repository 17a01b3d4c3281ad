"""Configuration: the schema engine, scenario and campaign tables, reference I/O, decks."""
