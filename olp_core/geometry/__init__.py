"""Geometry of seams and torch poses (mm, degrees at the surface; radians inside)."""
