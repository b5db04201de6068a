"""Exceptions raised by locodyn."""


class ModelError(ValueError):
    """A model description (URDF file, builder call, data file) is invalid.

    The message names the source (file), the element (link, joint, field) and what was
    expected against what was found.
    """
