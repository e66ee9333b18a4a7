"""The exceptions dfc raises. Every one is a :class:`DfcError` and carries
the message the ``dfc`` command line prints for the same fault."""


class DfcError(Exception):
    """Base class of every error dfc raises."""


class ArgumentError(DfcError, ValueError):
    """An argument is wrong: an unknown name, a value of the wrong type, a
    shape that does not fit."""


class SimulationError(DfcError):
    """A system could not be opened or run: a file, an FMU, a connection,
    a failed step."""


class StudyError(DfcError):
    """A sweep study is wrong (its file, line and key are in the message),
    or its results file cannot be used."""


class NumericsError(DfcError, ValueError):
    """The numerical core refused its input (a singular matrix, a period
    that is not positive, a pole on the unit circle, ...)."""


__all__ = ["DfcError", "ArgumentError", "SimulationError", "StudyError", "NumericsError"]
