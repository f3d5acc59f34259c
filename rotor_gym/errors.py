"""Exceptions raised by rotor_gym."""


class SolverDivergenceError(RuntimeError):
    """The free-wake solution stopped being physical (non-finite or runaway values).

    Attributes
    ----------
    step : int
        Index of the time step at which the divergence was detected.
    quantity : str
        What was found non-finite or out of bounds.
    """

    def __init__(self, step: int, quantity: str, detail: str = ""):
        self.step = int(step)
        self.quantity = quantity
        msg = f"solver diverged at step {step}: {quantity}"
        if detail:
            msg += f" ({detail})"
        super().__init__(msg)
