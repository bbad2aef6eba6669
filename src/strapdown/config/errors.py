"""The error of a bad configuration value: :class:`ConfigError` (file, line, dotted key)."""
from __future__ import annotations

from strapdown.errors import InputError

__all__ = ["ConfigError"]


class ConfigError(InputError):
    """A bad configuration value; names the file, line (if found) and dotted key.

    ``str()`` is one line: ``FILE, line N, key 'imu.gyro.arw': message``.
    The key is also in :attr:`column` (and :attr:`key`).
    """

    def __init__(self, message: str, file: str | None = None, row: int | None = None,
                 key: str | None = None) -> None:
        self.key = key
        super().__init__(message, file=file, row=row, column=key)

    _column_label = "key"
