"""Checks of configuration values: one-line errors that name the field and its range.

Every config dataclass of the package (``ControllerConfig``, ``SafetyConfig``,
``GaitConfig``, ... and ``Scenario``) lists the range of each numeric field in a class
attribute ``RANGES`` (field name -> :class:`Range`); :func:`check_ranges` checks that
every numeric field is finite and inside its range, and that no numeric field lacks
one. Plain Python, no Drake: the bottom layer every other one may import.
"""

import math
from dataclasses import dataclass, fields, is_dataclass


class ScenarioError(ValueError):
    """A scenario file or value that cannot be used; the message is one line."""


def check(ok: bool, message: str) -> None:
    """Raise ScenarioError(message) unless ok."""
    if not ok:
        raise ScenarioError(message)


@dataclass(frozen=True)
class Range:
    """An interval of allowed values, closed unless ``low_open`` / ``high_open``."""

    low: float
    high: float
    unit: str = ""  # shown in messages, e.g. "s", "m", "N"
    low_open: bool = False
    high_open: bool = False

    def contains(self, value: float) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def __str__(self) -> str:
        left = "(" if self.low_open else "["
        right = ")" if self.high_open else "]"
        unit = f" {self.unit}" if self.unit else ""
        return f"{left}{_num(self.low)}, {_num(self.high)}{right}{unit}"


def positive(high: float, unit: str = "") -> Range:
    """(0, high]."""
    return Range(0.0, high, unit, low_open=True)


def _num(v: float) -> str:
    if float(v).is_integer() and abs(v) < 1e15:
        return str(int(v))
    return f"{v:g}"


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def check_value(name: str, value, allowed: Range) -> None:
    """ScenarioError unless value is a finite number in ``allowed``."""
    check(_is_number(value), f"{name} must be a number, got {value!r}")
    check(math.isfinite(value), f"{name} must be finite, got {value}")
    check(allowed.contains(value), f"{name} must be in {allowed}, got {_num(value)}")


def check_ranges(section: str, config) -> None:
    """Checks every numeric field of a config dataclass against ``config.RANGES``.

    ``section`` is the field's path in the scenario ("gait", "controller.gains.legs").
    A numeric field without a range is a programming error (ValueError).
    """
    assert is_dataclass(config)
    ranges = getattr(config, "RANGES", {})
    for f in fields(config):
        value = getattr(config, f.name)
        if not _is_number(value):
            continue
        if f.name not in ranges:
            raise ValueError(f"{type(config).__name__}.{f.name} has no entry in RANGES")
        check_value(f"{section}.{f.name}" if section else f.name, value, ranges[f.name])


def check_choice(name: str, value, choices) -> None:
    """ScenarioError unless value is one of choices."""
    check(value in choices, f"{name} must be one of {tuple(choices)}, got {value!r}")
