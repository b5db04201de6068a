"""Static descriptions of mobile multibody systems: Model, builder, URDF import, built-in robots."""

from locodyn.model.builder import ModelBuilder
from locodyn.model.geometry import Geometry
from locodyn.model.model import Model
from locodyn.model.urdf import load_urdf

__all__ = ["Geometry", "Model", "ModelBuilder", "load_urdf"]
