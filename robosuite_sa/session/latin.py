"""The balanced Latin square that counterbalances a study's conditions (no simulator imports:
the online survey uses it too)."""

from __future__ import annotations

from robosuite_sa.errors import InvalidConfig

__all__ = ["balanced_latin_square"]


def balanced_latin_square(n: int) -> list[list[int]]:
    """The rows of a balanced Latin square (Williams design) over ``n`` conditions.

    The first row is ``0, 1, n-1, 2, n-2, 3, ...``; row ``r`` adds ``r`` to every entry,
    modulo ``n``. Every condition then appears once in every position, and (for even ``n``)
    every condition immediately follows every other exactly once, so first-order carry-over
    effects are balanced with ``n`` participants. For odd ``n`` no square of ``n`` rows does
    that; the usual construction adds the ``n`` rows reversed, and the ``2 n`` rows together
    balance it (every ordered pair adjacent exactly twice).

    Args:
        n: the number of conditions, at least 1.

    Returns:
        ``n`` rows (``2 n`` for odd ``n > 1``), each a permutation of ``range(n)``.

    Raises:
        InvalidConfig: for ``n < 1``.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidConfig(f"a Latin square needs at least 1 condition, got {n!r}")
    first, low, high = [0], 1, n - 1
    while len(first) < n:
        first.append(low)
        low += 1
        if len(first) < n:
            first.append(high)
            high -= 1
    rows = [[(c + r) % n for c in first] for r in range(n)]
    if n % 2 and n > 1:
        rows += [row[::-1] for row in rows]
    return rows
