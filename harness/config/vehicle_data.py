"""The GHAME3 point-mass model, built from the decks shipped in ``aircraft/decks``."""

from __future__ import annotations

from functools import lru_cache

from aircraft.decks import deck_text
from guidance.vehicle import GhameModel

__all__ = ["deck_text", "load_ghame3"]


@lru_cache(maxsize=1)
def load_ghame3() -> GhameModel:
    """The GHAME3 point-mass model used by the guidance and the point-mass plant."""
    return GhameModel.from_decks(
        deck_text("ghame3_aero_deck.asc"), deck_text("ghame3_prop_deck.asc")
    )
