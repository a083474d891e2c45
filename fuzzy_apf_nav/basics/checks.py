"""Range checks shared by the parameter classes of ``core``: a bad value is refused by its name.

Every parameter class refuses, at construction, a value that is not a finite real number or
lies outside its range, with a ``ValueError`` that names the field and what was expected
(``APFParams.d0 must be finite and > 0, got -1.0``), so a typo in a parameter file fails
where it is read instead of as a NaN in a control loop.
"""

import math
from numbers import Integral, Real


def _require(label, value, strict):
    """Raise ``ValueError`` unless ``value`` is a finite real number > 0 (``strict``) or >= 0."""
    ok = isinstance(value, Real) and math.isfinite(value) and (
        value > 0.0 if strict else value >= 0.0)
    if not ok:
        raise ValueError(f"{label} must be finite and {'>' if strict else '>='} 0, "
                         f'got {value!r}')


def require_positive(label, value):
    """Refuse ``value`` unless it is finite and > 0; ``label`` names it in the message."""
    _require(label, value, True)


def require_non_negative(label, value):
    """Refuse ``value`` unless it is finite and >= 0; ``label`` names it in the message."""
    _require(label, value, False)


def require_count(label, value, minimum):
    """Refuse ``value`` unless it is an integer (not a bool) of at least ``minimum``.

    A count given as ``2.5`` or ``True`` is a typo, not a count: it is refused rather than
    truncated.
    """
    if isinstance(value, bool) or not isinstance(value, Integral) or value < minimum:
        raise ValueError(f'{label} must be an integer >= {minimum}, got {value!r}')


def check_fields(params, positive=(), non_negative=()):
    """Refuse the fields of ``params`` named in ``positive`` (> 0) or ``non_negative`` (>= 0).

    The messages name the field as ``ClassName.field``.
    """
    owner = type(params).__name__
    for name in positive:
        require_positive(f'{owner}.{name}', getattr(params, name))
    for name in non_negative:
        require_non_negative(f'{owner}.{name}', getattr(params, name))
