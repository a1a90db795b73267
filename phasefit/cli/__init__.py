"""The ``phasefit`` command: a thin layer over the library.

Importing this package imports nothing else (nor does ``import phasefit``): the console entry
``phasefit = "phasefit.cli:main"`` is inside :func:`main`, which turns Ctrl-C into one line and
exit status 130, before numpy, scipy and the command modules are loaded.
"""

from .main import main

__all__ = ["main"]
