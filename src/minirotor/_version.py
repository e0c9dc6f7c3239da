"""The version of minirotor, in its own module so that every layer can name it without a cycle."""

__version__ = "0.1.0"
