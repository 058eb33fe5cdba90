"""Deprecated name of :mod:`mqteach.validation`, kept while imports switch over."""

from .validation import *  # noqa: F403
from .validation import __all__, _show  # noqa: F401
