"""Import of the `solstice` Python package, with a message saying how to install it."""

_INSTALL_HINT = (
    "the 'solstice' Python package is not importable from Blender's Python: install it with "
    "'python3 -m pip install --target DIR ./bindings/python' and put DIR on PYTHONPATH "
    "(see bindings/blender/README.md)"
)


def solstice():
    """The `solstice` module; raises ImportError with installation advice if it is missing."""
    try:
        import solstice as module
        import solstice.host  # noqa: F401 - the add-on needs the host helpers
    except ImportError as e:
        raise ImportError(f"{_INSTALL_HINT} ({e})") from e
    return module
