"""The fuselage: body-condition set-up on the grid and the surface read-out (NumPy)."""
from .condition import BodyCondition, body_condition
from .surface import BodySurface, body_surface

__all__ = ["BodyCondition", "body_condition", "BodySurface", "body_surface"]
