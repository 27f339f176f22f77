"""2-D objects: validated polygons with holes, loading, boundary queries."""

from .io import UNITS, as_object, load_object, object_to_dict
from .objects import Object2D, Segments

__all__ = ["UNITS", "Object2D", "Segments", "as_object", "load_object", "object_to_dict"]
