"""The error of a CalculiX run."""


class CcxError(RuntimeError):
    """ccx failed (non-zero exit or an *ERROR line); the message carries the error lines."""
