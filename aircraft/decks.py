"""The GHAME data decks shipped with the aircraft (``aircraft/decks``): the vehicle's truth data."""

from __future__ import annotations

from importlib import resources

__all__ = ["deck_text"]


def deck_text(name: str) -> str:
    """Return the text of a shipped deck, e.g. ``"ghame3_aero_deck.asc"``."""
    return resources.files("aircraft").joinpath("decks", name).read_text()
