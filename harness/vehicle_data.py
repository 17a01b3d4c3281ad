"""Load the GHAME data decks shipped with the harness (``harness/data/ghame``)."""

from __future__ import annotations

from functools import lru_cache
from importlib import resources

from guidance.vehicle import GhameModel


def deck_text(name: str) -> str:
    """Return the text of a shipped deck, e.g. ``"ghame3_aero_deck.asc"``."""
    return resources.files("harness").joinpath("data", "ghame", name).read_text()


@lru_cache(maxsize=1)
def load_ghame3() -> GhameModel:
    """The GHAME3 point-mass model used by the guidance and the point-mass plant."""
    return GhameModel.from_decks(
        deck_text("ghame3_aero_deck.asc"), deck_text("ghame3_prop_deck.asc")
    )
