"""A declared parameter: its name, default, valid range, unit and how a panel shows it.

A module that brings parameters (a path, later an orientation mode or a control term)
declares each one where it is defined, as a :class:`Param`; validation, the CLI's
``--set`` parsing, the app's sliders and the error messages all read that one
declaration, so nothing repeats a range or a unit.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Sequence

from gyrodemo.errors import InvalidScenario
from gyrodemo.messages import quote

Value = float | tuple[float, ...] | str | None
"""A parameter's value: one number, a tuple of numbers (a vector), a text (a word to
write), or None (the default)."""


@dataclasses.dataclass(frozen=True)
class Slider:
    """How a panel shows a numeric parameter: the slider's label, ends and step."""

    label: str
    low: float
    high: float
    step: float


@dataclasses.dataclass(frozen=True)
class Param:
    """One parameter, declared once.

    Attributes:
        name: Its flat name, the public address (``--set name=...``, a TOML key).
        default: Its value when a scenario does not set it.
        low, high: The valid range of the number, or of every entry of a vector.
        unit: SI unit, for labels and messages ('' = dimensionless).
        doc: One line on what it does.
        lengths: () for a number; else the allowed entry counts of a vector.
        optional: A vector that may be None (then the path picks a value itself).
        slider: How a panel shows it (None: no slider, e.g. a vector).
        chars: A text parameter's allowed characters ('' = a number or a vector); its
            length is 1 to ``high`` characters, not only spaces.

    """

    name: str
    default: Value
    low: float
    high: float
    unit: str
    doc: str
    lengths: tuple[int, ...] = ()
    optional: bool = False
    slider: Slider | None = None
    chars: str = ""

    @property
    def is_vector(self) -> bool:
        """True when the value is a tuple of numbers, not one number."""
        return bool(self.lengths)

    @property
    def is_text(self) -> bool:
        """True when the value is a text of :attr:`chars`."""
        return bool(self.chars)

    def range_text(self) -> str:
        """The valid range as ``[low, high]`` with its unit."""
        unit = f" {self.unit}" if self.unit else ""
        return f"[{self.low:g}, {self.high:g}]{unit}"

    def valid_text(self) -> str:
        """What a value may be, in words, for an error message."""
        if self.is_text:
            return f"1 to {self.high:g} characters of {quote(self.chars)}, not only spaces"
        if not self.is_vector:
            return f"a number in {self.range_text()}"
        counts = " or ".join(str(n) for n in self.lengths)
        none = "none or " if self.optional else ""
        return f"{none}{counts} comma-separated numbers, each in {self.range_text()}"

    def check(self, value: object) -> Value:
        """``value`` in canonical form (a float, a tuple of floats, or None), if valid.

        Raises:
            InvalidScenario: Wrong type, wrong entry count, not finite or out of range;
                the message names the parameter and says what is valid.

        """
        if self.is_text:
            return self._text(value)
        if not self.is_vector:
            if not _is_number(value):
                raise InvalidScenario(
                    f"{self.name} must be {self.valid_text()}, got {quote(value)}"
                )
            return self._in_range(float(value), value)  # type: ignore[arg-type]  # a checked Real
        if value is None and self.optional:
            return None
        if not isinstance(value, (tuple, list)) or not all(_is_number(x) for x in value):
            raise InvalidScenario(f"{self.name} must be {self.valid_text()}, got {quote(value)}")
        if len(value) not in self.lengths:
            counts = " or ".join(str(n) for n in self.lengths)
            raise InvalidScenario(f"{self.name} must have {counts} entries, got {len(value)}")
        return tuple(self._in_range(float(x), x) for x in value)

    def _text(self, value: object) -> str:
        if not isinstance(value, str):
            raise InvalidScenario(f"{self.name} must be {self.valid_text()}, got {quote(value)}")
        if not 1 <= len(value) <= self.high or not value.strip():
            raise InvalidScenario(
                f"{self.name} must be {self.valid_text()}, got {len(value)} characters"
            )
        lacking = sorted(set(value) - set(self.chars))
        if lacking:
            shown = ", ".join(quote(c) for c in lacking[:5]) + (" …" if len(lacking) > 5 else "")
            raise InvalidScenario(
                f"{self.name} has characters it cannot take ({shown}); valid: {self.valid_text()}"
            )
        return value

    def _in_range(self, x: float, given: object) -> float:
        if not math.isfinite(x) or not self.low <= x <= self.high:
            raise InvalidScenario(
                f"{self.name}={quote(given)} is out of range; valid range is {self.range_text()}"
            )
        return x


def _is_number(x: object) -> bool:
    """A real number (int, float, numpy scalar) but not a bool, and not too big for a float."""
    if not isinstance(x, numbers.Real) or isinstance(x, bool):
        return False
    try:
        float(x)
    except OverflowError:
        return False
    return True


def by_name(params: Sequence[Param]) -> dict[str, Param]:
    """``{name: param}``."""
    return {p.name: p for p in params}


_DECLARED: dict[str, Param] = {}
_SECTION: dict[str, str] = {}


def declare(params: Sequence[Param], section: str, owner: str) -> None:
    """Register the parameters a plug-in module brings (a path, a gain schedule, ...).

    They become settings with flat names, stored in ``Scenario.plugin_params``. A name two
    plug-ins share must be declared the same way by both: a flat name means one thing.

    Raises:
        ValueError: A name clashes with a different declaration; nothing is registered.

    """
    for param in params:
        known = _DECLARED.get(param.name)
        if known is not None and known != param:
            raise ValueError(f"{owner} declares {param.name!r} differently from another plug-in")
    for param in params:
        _DECLARED[param.name] = param
        _SECTION[param.name] = section


def declared() -> dict[str, Param]:
    """Every plug-in parameter by flat name."""
    return dict(_DECLARED)


def declared_section(name: str) -> str:
    """The part of the run a plug-in parameter sets (path, law, ...)."""
    return _SECTION[name]
