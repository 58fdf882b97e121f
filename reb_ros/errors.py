"""Error classes of reb_ros: one per area, each message a sentence naming key, value, reason."""


class RebError(Exception):
    """Base class of every error raised by reb_ros."""


class SpecError(RebError):
    """A bearing specification is malformed or physically impossible."""


class ModelError(RebError):
    """A model cannot be built from a (valid) specification, or a command is invalid."""


class IntegrationError(RebError):
    """The time integration failed (non-finite state, excessive penetration)."""

    def __init__(self, message: str, time: float = float('nan'), where: str = '') -> None:
        super().__init__(message)
        self.time = time
        self.where = where


class BagError(RebError):
    """A bag cannot be written or read."""


class TopicError(RebError):
    """A topic tool cannot do what it was asked (bad type, value, field or timeout)."""


class BagTruncatedError(BagError):
    """
    A bag's writer did not finish it (it died, or is still writing): the bag can be recovered.

    Attributes
    ----------
    path : str
        The bag directory.
    """

    def __init__(self, message: str, path: str = '') -> None:
        super().__init__(message)
        self.path = path
