"""The root error of mfi_bringup and the launcher's."""


class MfiBringupError(ValueError):
    """Root of every error raised by mfi_bringup."""


class LaunchError(MfiBringupError):
    """A graph description that cannot be run (one line: the key, the value, what is allowed)."""
