"""fpcell: offline programming for robotic automated fiber placement cells."""

__version__ = "0.1.0"
