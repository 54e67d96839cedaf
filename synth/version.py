"""The version of synth (``synth.__version__``), for the layers that print it."""

__version__ = "0.1.0"
