"""The one registry shape every plug-in family uses: kinds, in registration order."""

from __future__ import annotations

from typing import Generic, TypeVar

T = TypeVar("T")


class Registry(Generic[T]):
    """Plug-ins of one family by ``kind`` (paths, orientation modes, APE shapes, ...).

    Args:
        what: The family's name in messages, e.g. ``"path"``.

    """

    def __init__(self, what: str):
        self._what = what
        self._items: dict[str, T] = {}

    def check_free(self, kind: str, same: type) -> None:
        """Refuse ``kind`` if a plug-in other than the class ``same`` has it.

        Raises:
            ValueError: The kind is taken; the message names the family.

        """
        taken = self._items.get(kind)
        if taken is not None and (taken if isinstance(taken, type) else type(taken)) is not same:
            raise ValueError(f"{self._what} {kind!r} is already registered")

    def add(self, kind: str, item: T, same: type) -> None:
        """Register ``item`` (the class ``same``, or an instance of it) as ``kind``.

        Raises:
            ValueError: Another plug-in has the kind (see :meth:`check_free`).

        """
        self.check_free(kind, same)
        self._items[kind] = item

    def kinds(self) -> tuple[str, ...]:
        """Every registered kind, in registration order."""
        return tuple(self._items)

    def items(self) -> list[tuple[str, T]]:
        """(kind, plug-in) pairs, in registration order."""
        return list(self._items.items())

    def get(self, kind: str) -> T:
        """The plug-in registered as ``kind``.

        Raises:
            KeyError: No such kind; the message lists the valid ones.

        """
        try:
            return self._items[kind]
        except KeyError:
            valid = ", ".join(self._items)
            raise KeyError(f"unknown {self._what} {kind!r}; valid: {valid}") from None
