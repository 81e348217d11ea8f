"""Exceptions of gearsweep (raised by the Rust library through ``gearsweep._native``)."""

from typing import Optional


class GearsweepError(RuntimeError):
    """A failure of the library that is not a config error (a result directory of
    another spec, a missing GPU adapter, a solver that did not converge...)."""

    def __init__(self, message: str, *_: object) -> None:
        super().__init__(message)
        self.message = message


class ConfigError(GearsweepError, ValueError):
    """A config (or sweep spec, or argument) that cannot be used.

    Attributes:
        key: the dotted key path (``gears.pinion.tip_relief.amplitude_um``), or the
            argument name (``torque_n_m``).
        value: the value found, as text (None when the key is missing or mistyped).
        rule: the rule it breaks, with the limit.
    """

    def __init__(self, message: str, key: Optional[str] = None, value: Optional[str] = None,
                 rule: Optional[str] = None) -> None:
        super().__init__(message)
        self.key = key or ""
        self.value = value
        self.rule = rule or message


class CaseFailed(GearsweepError):
    """A dynamic case that did not finish (``status`` other than ``"ok"``).

    Attributes:
        reason: why, as the CLI records it in ``failure_reason``.
        result: the partial :class:`Result` (its fields as far as they were computed).
    """

    def __init__(self, reason: str, result: object = None) -> None:
        super().__init__(f"case failed: {reason}")
        self.reason = reason
        self.result = result
