"""The exception hierarchy: one root type, one subclass per failure family."""

from __future__ import annotations


class PhyseditError(Exception):
    """Root of every error physedit raises on purpose."""


class InputFileError(PhyseditError):
    """A file could not be read: names the file, the line (for text formats) and the problem."""

    def __init__(self, path: object, problem: str, line: int | None = None):
        self.path = str(path)
        self.line = line
        self.problem = problem
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {problem}")


class ParameterError(PhyseditError, ValueError):
    """A parameter is out of range or of the wrong shape; the message says what is valid."""


class SolverError(PhyseditError):
    """A solver did not converge or met an impossible problem."""


class PhyseditWarning(UserWarning):
    """Something was repaired or guessed on the way in (a dropped frame, a guessed unit)."""


def is_finite_non_negative(value: float) -> bool:
    """Whether ``value`` is a finite number >= 0 (NaN is not: it fails both comparisons)."""
    return value >= 0 and value < float("inf")


def require_non_negative_fields(record: object, label: str = "") -> None:
    """Raise ParameterError unless every dataclass field of ``record`` is a finite number >= 0.

    Args:
        record: A dataclass instance of numeric settings (thresholds, gains).
        label: Words put before the field name in the message, e.g. "qp gain".
    """
    from dataclasses import fields

    for item in fields(record):
        value = getattr(record, item.name)
        if not is_finite_non_negative(value):
            name = f"{label} {item.name}" if label else item.name
            raise ParameterError(f"{name} must be a non-negative number, got {value}")
