from pathlib import Path

import pytest

from guidance.vehicle import GhameModel

DECKS = Path(__file__).resolve().parents[2] / "harness" / "data" / "ghame"


@pytest.fixture(scope="session")
def ghame() -> GhameModel:
    return GhameModel.from_decks(
        (DECKS / "ghame3_aero_deck.asc").read_text(), (DECKS / "ghame3_prop_deck.asc").read_text()
    )
