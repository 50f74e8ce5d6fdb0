# The compiled module: the copy packaged beside the add-on (the zip), else an
# installed one (cmake --install puts it in Python's dist-packages).
try:
    from . import shellik  # noqa: F401
except ImportError:
    import shellik  # noqa: F401
