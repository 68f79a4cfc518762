"""Thin click commands over the library; shared options and the error → exit-code map."""
