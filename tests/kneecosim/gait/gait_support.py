"""Shared check of the gait tests: a bad file is refused with one GaitDataError line naming what is wrong."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from kneecosim.gait import GaitDataError


def expect_gait_error(call: Callable[[], object], *parts: str) -> GaitDataError:
    """Run `call`; it must raise a one-line GaitDataError (a ValueError, no chained cause) holding every part."""
    with pytest.raises(GaitDataError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message
    for part in parts:
        assert part in message, (part, message)
    assert isinstance(info.value, ValueError)
    assert info.value.__cause__ is None
    return info.value
