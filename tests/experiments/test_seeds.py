"""``--trials N`` / ``--seeds A:B``: parsing, the errors that name the option and the allowed
form, and the seeds an experiment resolves to."""

from __future__ import annotations

import pytest

from ackernav.errors import ConfigError
from ackernav.experiments.seeds import parse_seeds, resolve_seeds, seed_tuple, seeds_text


def test_a_range_is_python_range_semantics() -> None:
    assert parse_seeds("100:125") == tuple(range(100, 125))
    assert len(parse_seeds("100:125")) == 25
    assert parse_seeds("0:1") == (0,)
    assert parse_seeds(" 3 : 5 ") == (3, 4)


@pytest.mark.parametrize(("text", "why"), [
    ("5:5", "empty range"), ("9:3", "empty range"), ("-1:3", "negative"),
    ("2:-1", "negative"), ("a:b", "not of the form"), ("1.5:3", "not of the form"),
    ("3", "not of the form"), ("1:2:3", "not of the form"), ("", "not of the form"),
    ("1e2:200", "not of the form"), ("1_0:20", "not of the form")])
def test_bad_ranges_name_the_option_and_the_form(text: str, why: str) -> None:
    with pytest.raises(ConfigError) as err:
        parse_seeds(text)
    msg = str(err.value)
    assert msg.startswith("--seeds: ") and why in msg and "A:B" in msg
    assert "\n" not in msg


def test_trials_seeds_and_defaults() -> None:
    assert resolve_seeds(None, None, default_trials=2) == (0, 1)
    assert resolve_seeds(3, None, default_trials=2) == (0, 1, 2)
    assert resolve_seeds(None, "4:6", default_trials=2) == (4, 5)
    assert resolve_seeds(None, [7, 2], default_trials=2) == (7, 2)
    with pytest.raises(ConfigError, match="--trials and --seeds: give one"):
        resolve_seeds(2, "0:2", default_trials=2)
    with pytest.raises(ConfigError, match="--trials: must be >= 1, got 0"):
        resolve_seeds(0, None, default_trials=2)
    with pytest.raises(ConfigError, match="repeats"):
        seed_tuple([3, 3])
    with pytest.raises(ConfigError, match="integers >= 0"):
        seed_tuple([1, -2])
    with pytest.raises(ConfigError, match="empty"):
        seed_tuple([])


def test_seeds_text() -> None:
    assert seeds_text(range(100, 125)) == "seeds 100..124"
    assert seeds_text([4]) == "seed 4"
    assert seeds_text([1, 5, 9]) == "seeds 1, 5, 9"
