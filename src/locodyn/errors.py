"""Exceptions raised by locodyn."""


class ModelError(ValueError):
    """A model description (URDF file, builder call, data file) is invalid.

    The message names the source (file), the element (link, joint, field) and what was
    expected against what was found.
    """


class UnknownNameError(KeyError):
    """A name (body, frame, joint) that the model does not have; the message lists the names it has.

    A KeyError, printed as its message (a plain KeyError prints the repr of its argument).
    """

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""
