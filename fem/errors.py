"""The solvers' one error type for a solve that did not converge."""


class ConvergenceError(RuntimeError):
    """A load or time step did not converge. The message carries the residuals, the tolerance and the
    iterations; `residual` [N] and `iterations` hold the last ones where the raiser knows them."""

    def __init__(self, message: str, residual: float = float("nan"), iterations: int = -1):
        super().__init__(message)
        self.residual, self.iterations = residual, iterations
