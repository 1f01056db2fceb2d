"""Typed errors of the plant core: one root, MfiSimError."""


class MfiSimError(ValueError):
    """Root of every error raised by mfi_sim."""


class PlantConfigError(MfiSimError):
    """A configuration or command value is invalid.

    The message names the offending field and the allowed range.
    """
