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


class ModelWarning(UserWarning):
    """A model description was loaded after a repair (an inertia off by round-off or a sloppy CAD
    export, a massless link with an inertia) or holds a part that makes forward dynamics singular.

    The message names the source (file), the element (URDF link, body, joint), the problem found
    with its numbers, and what was done. ``strict=True`` (``load_urdf``, ``ModelBuilder``) turns
    the repairs into :class:`ModelError`; filter them with ``warnings.filterwarnings("ignore",
    category=locodyn.ModelWarning)``.
    """


class SingularModelError(ValueError):
    """Forward dynamics (``aba``, ``locomotion_dynamics`` with passive joints, ``simulate``) is
    singular at the state given: a joint's articulated inertia along its motion is zero (a moving
    subtree without inertia). The message names the joint and the reason."""
