"""The root error of mfi_common; each module's errors (BagError, ParameterError, MessageError)
derive from it, so a caller can catch everything this layer raises in one clause."""


class MfiCommonError(ValueError):
    """Root of every error raised by mfi_common (bags, parameters, messages)."""
